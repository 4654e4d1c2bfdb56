"""
The chain repeats itself: later configurations of the benches behind bench 1 are earlier ones.

Every handle behind the head is placed from the handle in front of it alone (the nearest chord
root behind it on the one path, at the link length), and every link behind the head bench has
the same length (``BenchGeometry``: one head bench, the rest alike).  So when handle i >= 2 is
at time t where handle i - 1 was at an earlier time t*, the handles i, i + 1, ... at t are
exactly the handles i - 1, i, ... at t*: bench i + m at t is bench i - 1 + m at t* for every
m >= 0, and any property of benches behind bench 1 (a pair's clearance, a handle's jump) at t
was already met at t*.

Such a t* exists inside a window [t_start, t_end] once t is past ``repeat_time``: every handle
i >= 2 has then reached the place handle i - 1 held at t_start, and handles advance
continuously along the path (positive speeds), so handle i - 1 passed there in between.
Applying this down to bench 1, everything that happens in the window happens, no later,
either before ``repeat_time`` (about one link of travel after t_start) or to benches 0 and 1
(handles 0, 1 and 2).

Nothing here needs the spiral: only that handle k + 1 is a function of handle k's place on
one fixed path and that handles move continuously (so handle i - 1 passes every place between
its positions at t_start and t). It holds as well on a route of your own
(``scenarios.route_scenario``) whose motion no handle leaps on
(``followability.check_followable``), even where a handle moves backwards for a while.
"""

import numpy as np

from .arguments import ChainError


def repeat_time(scenario, t_start: float, t_end: float) -> float:
    """
    First time (s) at which every handle i >= 2 is at or past where handle i - 1 was at t_start.

    Found by stepping with the handles' exact speeds and checked on the placed chain (so it may
    lie a little after the exact moment, never before); t_end when that is not reached inside
    the window or the chain cannot be placed.  ``scenario``: a ``scenarios.Scenario``.

    On the contest's coil-in the handles behind the head bench are 1.65 m apart (chord; the
    arc is a little longer on ring 16, r = 8.8 m); the steps go 5 % beyond:

    >>> from dragon_kinematics.scenarios import coil_in
    >>> 1.65 < repeat_time(coil_in(), 0.0, 300.0) < 1.05 * 1.66
    True
    """
    links = scenario.geometry.link_lengths()
    if links.size < 2:
        return float(t_start)               # no handle behind bench 1's rear one
    speed_floor = 1e-3 * abs(scenario.head_speed)
    try:
        s, speeds = _placed(scenario, t_start, links)
        target = s[1:-1]                    # handle i - 1 at t_start, for i = 2 ... n
        t = float(t_start)
        for _ in range(32):
            behind = target - s[2:]
            if behind.max() <= 0.0:
                return t
            speed = np.abs(speeds[2:])
            t += 1.05 * float(np.max(behind / np.maximum(speed, speed_floor))) + 1e-9
            if t >= t_end:
                return float(t_end)
            s, speeds = _placed(scenario, t, links)
    except ChainError:
        pass
    return float(t_end)


def _placed(scenario, t, links):
    """Return (s (H,), signed speeds (H,)) of the chain at time t (s)."""
    placed, speeds = scenario.placement(np.array([t]))
    return placed.s[:, 0], speeds[:, 0]
