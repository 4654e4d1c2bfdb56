"""
The least clearance of a moving dragon over a time window, by branch and bound.

The step bound of ``_step_bound`` discards every step whose lower bound is within ``tol`` of
the best sample so far and halves the others; SAT gaps (lower bounds) prune, and a gap that
beats the best becomes an exact clearance. Lengths m, times s.
"""

import dataclasses
from dataclasses import dataclass
import math

import numpy as np

from ._search_grid import check_window, MIN_WIDTH, phase_chunks, split_steps
from ._step_bound import step_lower_bound, Steps
from ._swept_pairs import coarse_steps
from .frame_check import check_rectangles
from .sat import signed_clearance

__all__ = ['min_clearance_over', 'MinClearance']


@dataclass(frozen=True)
class MinClearance:
    """
    Least signed clearance over a time window (``min_clearance_over``).

    value: m, the least clearance found at a sample, within ``tol`` of the true minimum
    (lower_bound <= true minimum <= value); time: s, where it was found; bench_a < bench_b.
    """

    value: float
    lower_bound: float
    time: float
    bench_a: int
    bench_b: int
    frames_evaluated: int


def min_clearance_over(scenario, t_start, t_end, tol=1e-5, use_repeats=True):
    """
    Least signed clearance (m) of all non-adjacent pairs over [t_start, t_end] (s).

    Branch and bound with the step bound of the module docstring, on the exact clearance:
    steps whose lower bound is within ``tol`` (m) of the best sample so far are discarded, the
    others halved.  ``use_repeats`` as in ``earliest_contact``.  Returns ``MinClearance``.
    Raises ValueError for a bad window or tol and ChainError when the chain cannot be placed
    in the window.
    """
    t_start, t_end = check_window(scenario, t_start, t_end)
    if not (math.isfinite(tol) and tol > 0.0):
        raise ValueError(f'tol must be finite and positive, got {tol!r}')
    best = (math.inf, t_start, -1, -1)
    pending = []
    evaluated = 0
    for frames, rows in phase_chunks(scenario, t_start, t_end, use_repeats):
        evaluated += len(frames.times)
        # A first upper bound from a few whole frames; the steps' own samples improve it.
        least, where, pair = _frames_least(frames, every=8)
        if least < best[0]:
            best = (least, float(frames.times[where]), pair[0], pair[1])
        # SAT gaps (lower bounds) prune; exact clearances only where a gap beats the best.
        # (A gap below the best sample becomes exact, so no pair is split for ever on a gap
        # that stays below its true clearance.)
        chunk = coarse_steps(frames, level=best[0] - tol, rows=rows)
        ends = []
        for times, values in ((chunk.t0, chunk.v0), (chunk.t1, chunk.v1)):
            low = np.flatnonzero(values.clearance < best[0])
            if len(low):
                k = np.searchsorted(frames.times, times[low])
                exact = signed_clearance(frames.rects.take((k, chunk.a[low])),
                                         frames.rects.take((k, chunk.b[low])))
                clearance = values.clearance.copy()
                clearance[low] = exact
                values = dataclasses.replace(values, clearance=clearance)
                j = int(np.argmin(exact))
                if exact[j] < best[0]:
                    i = low[j]
                    best = (float(exact[j]), float(times[i]), int(chunk.a[i]), int(chunk.b[i]))
            ends.append(values)
        pending.append(Steps(chunk.t0, chunk.t1, chunk.a, chunk.b, ends[0], ends[1]))
    steps = Steps.concat([p for p in pending if p is not None])
    while steps is not None and len(steps.t0):
        keep = step_lower_bound(steps.v0, steps.v1, steps.t1 - steps.t0) < best[0] - tol
        keep &= (steps.t1 - steps.t0) > MIN_WIDTH
        if not keep.any():
            break
        halves, n, found = split_steps(steps.take(keep), scenario, upper=best[0])
        evaluated += n
        if found is not None and found[0] < best[0]:
            best = found
        steps = halves
    lower = best[0] - tol
    if steps is not None and len(steps.t0):
        bound = step_lower_bound(steps.v0, steps.v1, steps.t1 - steps.t0)
        lower = min(lower, float(bound.min()))
    return MinClearance(best[0], lower, best[1], best[2], best[3], evaluated)


def _frames_least(frames, every=1):
    """Exact least clearance over every n-th frame of a chunk: (value, frame index, (a, b))."""
    best = (math.inf, 0, (-1, -1))
    for k in range(0, len(frames.times), every):
        check = check_rectangles(frames.rects.take(k))
        if check.min_clearance < best[0]:
            best = (check.min_clearance, k, check.min_pair)
    return best
