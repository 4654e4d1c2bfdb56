"""
Which bench pairs can meet during a step, and which pair-steps the step bound cannot clear.

Over a step a bench's centre runs along (near) the chord between its samples, so the bench
stays inside a circle about the chord's midpoint (``swept_circles``); pairs whose circles stay
apart cannot meet in that step and are cleared without being looked at, for a whole batch of
steps at once (one ``circle_pairs`` call, ``step_pairs``; a few rows against all benches,
``row_pairs``).
``coarse_steps`` then clears what bounding circles and the step bound of ``_step_bound``
can, and returns the rest. On a route of your own (frames with ``handle_s``) the circles and
the circle test use the handles' travel instead of rates (``_step_bound.route_lower_bound``):
a bench's centre, the mean of its handles, moves at most D = (travel front + travel rear) / 2
over a step, so it stays in the ellipse |x - c0| + |x - c1| <= D, inside the circle of
radius D / 2 about the chord's midpoint. Lengths m, times s.
"""

import numpy as np

from ._moving_benches import flat
from ._step_bound import pair_values, step_lower_bound, Steps, sup_over_step
from .broad_phase import circle_pairs, order_statistic

__all__ = ['coarse_steps', 'row_pairs', 'step_pairs', 'swept_circles']


def centre_travel(frames):
    """On a route: how far (m) each bench's centre can move over each step, (T-1, B)."""
    travel = np.abs(np.diff(frames.handle_s, axis=0))
    return 0.5 * (travel[:, :-1] + travel[:, 1:])


def swept_circles(frames):
    """Circles (centre (T-1, B, 2), radius (T-1, B)) that hold each bench over each step."""
    h = np.diff(frames.times)[:, None]
    c0, c1 = frames.rects.center[:-1], frames.rects.center[1:]
    if frames.handle_s is not None:
        return 0.5 * (c0 + c1), frames.rects.radius[:-1] + 0.5 * centre_travel(frames)
    chord = (c1 - c0) / h[..., None]
    dev0 = np.hypot(*np.moveaxis(frames.v_center[:-1] - chord, -1, 0))
    dev1 = np.hypot(*np.moveaxis(frames.v_center[1:] - chord, -1, 0))
    grown = (frames.rects.radius[:-1] + 0.5 * np.hypot(*np.moveaxis(c1 - c0, -1, 0))
             + 0.5 * h * sup_over_step(dev0, dev1))
    return 0.5 * (c0 + c1), grown


def row_pairs(frames, reach, rows):
    """
    Broad phase of the pairs (first in ``rows``, second > first + 1) over every step.

    The same swept circles as ``step_pairs``; a few rows against all benches need no tree.
    """
    centre, grown = swept_circles(frames)
    n = grown.shape[1]
    parts = []
    for row in rows:
        if row + 2 >= n:
            continue
        d = centre[:, row + 2:] - centre[:, row:row + 1]
        gap = np.hypot(d[..., 0], d[..., 1]) - grown[:, row:row + 1] - grown[:, row + 2:]
        frame, other = np.nonzero(gap <= reach)
        parts.append((frame, np.full(frame.shape, row), other + row + 2))
    if not parts:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty, empty
    return tuple(np.concatenate(arrays).astype(np.intp) for arrays in zip(*parts))


def step_pairs(frames, reach):
    """
    Broad phase of every step of a chunk at once: (frame, first, second) index arrays.

    Over step i a bench's centre runs from c_i to c_{i+1}; it strays from that chord by at
    most (h / 2) sup |v_c - (c_{i+1} - c_i) / h|, so the bench stays inside the circle about
    the chord midpoint of radius R + |c_{i+1} - c_i| / 2 + that deviation (its bounding circle
    turns with it).  Step i keeps the non-adjacent pairs whose such circles come within
    ``reach``.  All steps share one ``circle_pairs`` call: step i's midpoints are lifted to
    height i * spacing, far above any query radius, so pairs never mix steps.  The common
    radius (90th percentile) sizes its grid's cells; the few benches above it (the head
    bench) are queried on their own.
    """
    n_steps = len(frames.times) - 1
    centre, grown = swept_circles(frames)
    n = grown.shape[1]
    # Far above any query radius (circle_pairs queries at most 2 largest + reach), and the
    # same within a step, so the lifted distance of a pair of one step is its planar one.
    spacing = 4.0 * (float(grown.max()) + reach) + 1.0
    lift = np.repeat(np.arange(n_steps) * spacing, n)[:, None]
    points = np.hstack([centre.reshape(-1, 2), lift])
    a, b = circle_pairs(points, grown.ravel(), order_statistic(grown, 0.9), reach)
    frame, first, second = a // n, a % n, b % n
    keep = second - first > 1
    return frame[keep].astype(np.intp), first[keep].astype(np.intp), second[keep].astype(np.intp)


def coarse_steps(frames, level=0.0, rows=None):
    """
    Pair-steps of consecutive frames whose clearance may drop to ``level`` (m), as Steps.

    ``step_pairs`` (or ``row_pairs`` for the pairs of ``rows`` only) keeps the pairs whose
    swept circles come within ``level``; the others stay above it.  Of those, pairs whose
    bounding-circle gap (a lower bound of the clearance, moving at most at the relative centre
    speed) stays above ``level`` are cleared; the rest are tested with the tight step bound on
    their SAT gaps.
    """
    times = frames.times
    if rows is None:
        frame, first, second = step_pairs(frames, max(level, 0.0))
    else:
        frame, first, second = row_pairs(frames, max(level, 0.0), rows)
    f = flat(frames)
    rad = frames.rects.radius.ravel()
    h = times[frame + 1] - times[frame]

    def circle(k):
        ia, ib = k * f['n'] + first, k * f['n'] + second
        dx, dy = f['cx'][ib] - f['cx'][ia], f['cy'][ib] - f['cy'][ia]
        dvx, dvy = f['vx'][ib] - f['vx'][ia], f['vy'][ib] - f['vy'][ia]
        return (np.sqrt(dx * dx + dy * dy) - rad[ia] - rad[ib],
                np.sqrt(dvx * dvx + dvy * dvy))
    gap0, rel0 = circle(frame)
    gap1, rel1 = circle(frame + 1)
    if frames.handle_s is None:
        reach = sup_over_step(rel0, rel1) * h
    else:
        moved = centre_travel(frames)
        reach = moved[frame, first] + moved[frame, second]
    low = np.minimum(0.5 * (gap0 + gap1 - reach), np.minimum(gap0, gap1))
    keep = low <= level
    frame, first, second = frame[keep], first[keep], second[keep]
    h = times[frame + 1] - times[frame]
    v0 = pair_values(frames, frame, first, second)
    v1 = pair_values(frames, frame + 1, first, second)
    steps = Steps(times[frame], times[frame + 1], first, second, v0, v1)
    return steps.take(step_lower_bound(v0, v1, h) <= level)
