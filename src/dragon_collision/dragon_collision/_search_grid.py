"""
The time grid of the contact searches: coarse chunks, the phases of the repeat reduction, halving.

Coarse steps are COARSE_TRAVEL of head travel, evaluated CHUNK_TRAVEL at a time, so a search
that stops at a contact never places the harder configurations beyond it (near the spiral
centre). Past ``dragon_kinematics.repeats.repeat_time`` only the pairs of benches 0 and 1 are
followed (``contact_search``). ``split_steps`` halves pair-steps, evaluating each new time once.
Times s, lengths m.
"""

import dataclasses
import math

from dragon_kinematics.arguments import real
from dragon_kinematics.chain import ChainError
from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.repeats import repeat_time
import numpy as np

from ._moving_benches import sample_frames
from ._step_bound import pair_values, Steps
from .sat import signed_clearance

__all__ = ['check_window', 'CHUNK_TRAVEL', 'COARSE_TRAVEL', 'MIN_WIDTH', 'pair_clearance',
           'phase_chunks', 'split_steps']

# Coarse step, and the span of one batch of the coarse pass, in metres of head travel (short
# batches stop soon after a contact, before the harder placements near the spiral centre).
COARSE_TRAVEL = 2.0
CHUNK_TRAVEL = 16.0
# A step that still cannot be cleared at this width (s) is a grazing contact (c reaches 0).
MIN_WIDTH = 1e-9


def check_window(scenario, t_start, t_end):
    """Return (t_start, t_end) as floats; ValueError for a bad window or too few benches."""
    t_start, t_end = real('t_start', t_start), real('t_end', t_end)
    if not t_end > t_start:
        raise ValueError(f'need t_start < t_end, got [{t_start}, {t_end}]')
    if scenario.geometry.n_benches < 3:
        raise ValueError('fewer than three benches: no non-adjacent pair can touch')
    return t_start, t_end


def pair_clearance(scenario, a, b):
    """Return c_ab(t) as a scalar function of time (for the root finder)."""
    def clearance(t):
        fr = sample_frames(scenario, np.array([t]), b + 1)
        zero = np.zeros(1, dtype=np.intp)
        return float(signed_clearance(fr.rects.take((zero, zero + a)),
                                      fr.rects.take((zero, zero + b)))[0])
    return clearance


def split_steps(steps, scenario, upper=None):
    """
    Halve every step: return (both halves as Steps, number of new times, best sample).

    Mid values are SAT gaps (lower bounds).  With ``upper`` (m), mids whose gap is below it
    get their exact clearance, and the least of those is returned as (value, t, a, b), else
    None: only they can improve a best sample of ``upper``.
    """
    checkpoint()    # one halving round of a search: where a requested stop ends it
    mid = 0.5 * (steps.t0 + steps.t1)
    unique, where = np.unique(mid, return_inverse=True)
    frames = sample_frames(scenario, unique, int(steps.b.max()) + 1)
    vm = pair_values(frames, where, steps.a, steps.b)
    best = None
    if upper is not None:
        low = np.flatnonzero(vm.clearance < upper)
        if len(low):
            exact = signed_clearance(frames.rects.take((where[low], steps.a[low])),
                                     frames.rects.take((where[low], steps.b[low])))
            clearance = vm.clearance.copy()
            clearance[low] = exact
            vm = dataclasses.replace(vm, clearance=clearance)
            j = low[int(np.argmin(exact))]
            best = (float(clearance[j]), float(mid[j]), int(steps.a[j]), int(steps.b[j]))
    left = Steps(steps.t0, mid, steps.a, steps.b, steps.v0, vm)
    right = Steps(mid, steps.t1, steps.a, steps.b, vm, steps.v1)
    return Steps.concat([left, right]), len(unique), best


def coarse_chunks(scenario, t_start, t_end):
    """
    Yield Frames of the coarse grid over [t_start, t_end] chronologically, a chunk at a time.

    Consecutive chunks share their boundary frame.  When the chain cannot be placed at some
    grid time the chunk is cut before it, yielded, and ChainError is raised after it.
    """
    step = COARSE_TRAVEL / abs(scenario.head_speed)
    n_steps = max(1, int(math.ceil((t_end - t_start) / step)))
    grid = np.linspace(t_start, t_end, n_steps + 1)
    chunk = max(1, int(round(CHUNK_TRAVEL / COARSE_TRAVEL)))
    for lo in range(0, n_steps, chunk):
        checkpoint()
        times = grid[lo:min(lo + chunk, n_steps) + 1]
        try:
            yield sample_frames(scenario, times)
            continue
        except ChainError as error:
            failure = error
        good, bad = 0, len(times)          # largest placeable prefix, by bisection
        while bad - good > 1:
            checkpoint()
            mid = (good + bad) // 2
            try:
                sample_frames(scenario, times[:mid + 1])
                good = mid
            except ChainError:
                bad = mid
        if good >= 1:
            yield sample_frames(scenario, times[:good + 1])
        raise ChainError(f'the chain cannot be placed at t = {times[good + 1]:.6g} s '
                         f'(placeable up to {times[good]:.6g} s): {failure}')


def phases(scenario, t_start, t_end, use_repeats):
    """Return [(start, end, rows)]: all pairs (rows None) to ``repeat_time``, then rows 0, 1."""
    if not use_repeats:
        return [(t_start, t_end, None)]
    t_repeat = repeat_time(scenario, t_start, t_end)
    if t_repeat >= t_end:
        return [(t_start, t_end, None)]
    return [(t_start, t_repeat, None), (t_repeat, t_end, (0, 1))]


def phase_chunks(scenario, t_start, t_end, use_repeats):
    """Yield (Frames, rows) of the coarse grid of every phase, chronologically."""
    for start, end, rows in phases(scenario, t_start, t_end, use_repeats):
        for frames in coarse_chunks(scenario, start, end):
            yield frames, rows
