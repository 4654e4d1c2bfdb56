"""
The chain repeats itself: later configurations of the benches behind bench 1 are earlier ones.

Past ``repeat_time`` a search samples handles 0 to 2 only. Notes: docs/kinematics.md#repeats
"""

import numpy as np

from .arguments import ChainError

__all__ = ['repeat_time']


def repeat_time(scenario, t_start: float, t_end: float) -> float:
    """
    First time (s) at which every handle i >= 2 is at or past where handle i - 1 was at t_start.

    Stepped with exact speeds, checked on the placed chain: never before the exact moment. The
    coil-in's handles behind the head bench are 1.65 m apart (a little more along ring 16):

    >>> from dragon_kinematics.scenarios import coil_in
    >>> 1.65 < repeat_time(coil_in(), 0.0, 300.0) < 1.05 * 1.66
    True

    Parameters
    ----------
    scenario : dragon_kinematics.scenarios.Scenario
        The motion.
    t_start, t_end : float
        The window (s).

    Returns
    -------
    float
        s; t_end when not reached in the window or the chain cannot be placed.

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
