"""
The least clearance of a moving dragon over a time window, by branch and bound.

The step bound of ``_step_bound`` discards every step whose lower bound is within ``tol`` of
the best sample so far and halves the others; SAT gaps (lower bounds) prune, and a gap that
beats the best becomes an exact clearance. Lengths m, times s.
"""

import dataclasses
from dataclasses import dataclass
import math

from dragon_kinematics.arguments import positive
from dragon_kinematics.interrupt import checkpoint
import numpy as np

from ._search_grid import check_window, MIN_WIDTH, phase_chunks, split_steps
from ._step_bound import step_lower_bound, Steps
from ._swept_pairs import coarse_steps
from .frame_check import check_rectangles, least_of_pairs
from .sat import sat_gap, signed_clearance

__all__ = ['min_clearance_over', 'MinClearance']


@dataclass(frozen=True)
class MinClearance:
    """
    Least signed clearance over a time window (``min_clearance_over``).

    Past the contest's first contact (412.47 s) the head bench sinks into bench 8: over
    [412, 413] s the least clearance is the depth at the end, what one frame's check says.

    >>> from dragon_collision.frame_check import check_frame
    >>> from dragon_kinematics.scenarios import coil_in
    >>> scenario = coil_in()
    >>> least = min_clearance_over(scenario, 412.0, 413.0)
    >>> frame = check_frame(scenario.state(413.0).positions[:, 0], scenario.geometry)
    >>> least.time, (least.bench_a, least.bench_b), frame.min_pair, least.sign_proven
    (413.0, (0, 8), (0, 8), True)
    >>> abs(least.value - frame.min_clearance) < 1e-12, least.lower_bound <= least.value < 0.0
    (True, True)

    Parameters
    ----------
    value : float
        The least clearance (m) found at a sample, within ``tol`` of the true minimum.
    lower_bound : float
        A proven lower bound (m): lower_bound <= true minimum <= value.
    time : float
        Where value was found (s).
    bench_a, bench_b : int
        The pair there, bench_a < bench_b.
    frames_evaluated : int
        Chain placements the search made.
    sign_proven : bool
        The true minimum has the sign of value (<= 0: a contact; > 0: none), proven.

    """

    value: float
    lower_bound: float
    time: float
    bench_a: int
    bench_b: int
    frames_evaluated: int
    sign_proven: bool = False


def min_clearance_over(scenario, t_start, t_end, tol=1e-5, use_repeats=True,
                       certify_sign=False):
    """
    Least signed clearance (m) of all non-adjacent pairs over [t_start, t_end] (s).

    Branch and bound with the step bound of the module docstring, on the exact clearance:
    steps whose lower bound is within ``tol`` (m) of the best sample so far are discarded, the
    others halved. The closest pass before the contest's first contact: 0.87 mm between the
    head bench and bench 11, proven positive (``earliest_contact`` finds nothing before
    412.47 s).

    >>> from dragon_kinematics.scenarios import coil_in
    >>> least = min_clearance_over(coil_in(), 400.0, 412.0, tol=1e-6)
    >>> round(least.value * 1e3, 2), (least.bench_a, least.bench_b), least.sign_proven
    (0.87, (0, 11), True)
    >>> round(least.value - least.lower_bound, 15)      # the bound: tol below the sample
    1e-06

    Parameters
    ----------
    scenario : dragon_kinematics.scenarios.Scenario
        The motion.
    t_start, t_end : float
        The window (s).
    tol : float
        Accuracy (m, > 0) of the least clearance.
    use_repeats : bool
        Follow only benches 0 and 1 past ``repeat_time`` (the same answer), as
        ``earliest_contact``.
    certify_sign : bool
        Halve a step whose lower bound is <= 0 too while no contact has been found, so that a
        least clearance closer to zero than ``tol`` still comes with its sign proven
        (lower_bound > 0, or value <= 0), unless it grazes zero to within MIN_WIDTH.

    Returns
    -------
    MinClearance

    Raises
    ------
    ValueError
        A bad window or tol.
    ChainError
        The chain cannot be placed in the window.

    """
    t_start, t_end = check_window(scenario, t_start, t_end)
    tol = positive('tol', tol)
    best, steps, coarse = _coarse_pass(scenario, t_start, t_end, tol, use_repeats,
                                       certify_sign)
    best, steps, halved = _branch_and_bound(scenario, steps, best, tol, certify_sign)
    return _least(best, steps, tol, certify_sign, coarse + halved)


def _coarse_pass(scenario, t_start, t_end, tol, use_repeats, certify_sign):
    """
    Sample the coarse grid chunk by chunk: (best, pair-steps left to halve, frames evaluated).

    best = (clearance m, time s, bench_a, bench_b) of the least sample; the steps kept are
    those ``coarse_steps`` cannot clear above the best sample less ``tol`` (above 0 too when
    certifying a positive sign).
    """
    best = (math.inf, t_start, -1, -1)
    pending = []
    evaluated = 0
    for frames, rows in phase_chunks(scenario, t_start, t_end, use_repeats):
        evaluated += len(frames.times)
        # A first upper bound from the chunk's first frame (the pairs of ``rows`` where only
        # those are followed); the steps' own samples improve it. More whole frames cost more
        # than the pruning they buy: on coil-in, turnaround and pitch-search windows the same
        # values came 5-40 % sooner.
        least, where, pair = _first_frame_least(frames, rows)
        if least < best[0]:
            best = (least, float(frames.times[where]), pair[0], pair[1])
        level = best[0] - tol
        if certify_sign and best[0] > 0.0:
            level = max(level, 0.0)
        chunk = coarse_steps(frames, level=level, rows=rows)
        ends, best = _exact_ends(frames, chunk, best)
        pending.append(Steps(chunk.t0, chunk.t1, chunk.a, chunk.b, ends[0], ends[1]))
    return best, Steps.concat([p for p in pending if p is not None]), evaluated


def _exact_ends(frames, chunk, best):
    """
    Return ([values at t0, values at t1], best) of a chunk's steps, exact where they matter.

    SAT gaps (lower bounds) prune; exact clearances only where a gap beats the best sample.
    (A gap below the best sample becomes exact, so no pair is split for ever on a gap that
    stays below its true clearance.)
    """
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
    return ends, best


def _branch_and_bound(scenario, steps, best, tol, certify_sign):
    """
    Halve the steps whose lower bound may beat the best sample: (best, steps left, frames).

    A step is dropped once its bound is within ``tol`` of the best sample (above 0 too when
    certifying a positive sign) or it is MIN_WIDTH short; the steps left are those.
    """
    evaluated = 0
    while steps is not None and len(steps.t0):
        checkpoint()
        low = step_lower_bound(steps.v0, steps.v1, steps.t1 - steps.t0)
        keep = low < best[0] - tol
        if certify_sign and best[0] > 0.0:
            keep |= low <= 0.0
        keep &= (steps.t1 - steps.t0) > MIN_WIDTH
        if not keep.any():
            break
        halves, n, found = split_steps(steps.take(keep), scenario, upper=best[0])
        evaluated += n
        if found is not None and found[0] < best[0]:
            best = found
        steps = halves
    return best, steps, evaluated


def _least(best, steps, tol, certify_sign, evaluated):
    """Return the MinClearance of the best sample, with its lower bound and sign proof."""
    lower = best[0] - tol
    # Every step dropped on the way had a lower bound > 0 when certifying (or >= lower): only
    # the steps left (stopped at MIN_WIDTH) can leave the sign open.
    left = math.inf
    if steps is not None and len(steps.t0):
        left = float(step_lower_bound(steps.v0, steps.v1, steps.t1 - steps.t0).min())
        lower = min(lower, left)
    proven = best[0] <= 0.0 or lower > 0.0 or (certify_sign and left > 0.0)
    return MinClearance(best[0], lower, best[1], best[2], best[3], evaluated, proven)


def _first_frame_least(frames, rows=None):
    """
    Exact least clearance at the first frame of a chunk: (value, frame index 0, (a, b)).

    Over every non-adjacent pair, or with ``rows`` over the pairs of those benches only.
    """
    rects = frames.rects.take(0)
    if rows is None:
        check = check_rectangles(rects)
        return check.min_clearance, 0, check.min_pair
    n = rects.center.shape[0]
    first = np.concatenate([np.full(max(n - r - 2, 0), r) for r in rows])
    second = np.concatenate([np.arange(r + 2, n) for r in rows])
    if len(first) == 0:
        return math.inf, 0, (-1, -1)
    a, b = rects.take(first), rects.take(second)
    k, value = least_of_pairs(a, b, sat_gap(a, b))
    return value, 0, (int(first[k]), int(second[k]))
