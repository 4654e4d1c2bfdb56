"""
What the kinematics node plays, and when: its scenario settings and the playback clock (no rclpy).

``Playback`` is the clock (s). Design notes: docs/kinematics.md#playback
"""

import math

from . import contest
from .arguments import shown
from .dragon import Dragon  # noqa: F401  (the doctests' dragon)
from .inputs import COIL_IN_PITCH, HEAD_SPEED, SCENARIO_TIME, TURNAROUND_PITCH
from .scenarios import route_scenario

__all__ = ['Playback']

PATH = 'path'
SCENARIOS = ('coil_in', 'turnaround', PATH)
NO_PATH = ("no path received yet: publish a nav_msgs/Path on the kinematics node's 'path' "
           'topic or call its ~/set_path service first')
DEFAULT_WINDOW = {'coil_in': contest.COIL_IN_WINDOW_S,
                  'turnaround': contest.TURNAROUND_WINDOW_S}
_PITCH = {'coil_in': COIL_IN_PITCH, 'turnaround': TURNAROUND_PITCH}


def _check_scenario(name):
    if name not in SCENARIOS:
        raise ValueError('scenario must be one of %s, got %s' % (', '.join(SCENARIOS),
                                                                 shown(name)))


def _route(route):
    if route is None:
        raise ValueError(NO_PATH)
    return route


def build_scenario(name, dragon, route=None):
    """
    Return the scenario ``name`` of ``dragon`` (a ``Dragon``), at its pitch and head speed.

    ``route``: the last path a client sent, for 'path'. ValueError for an unknown name or 'path'
    before a path came.

    >>> build_scenario('coil_in', Dragon()).pitch
    0.55
    """
    _check_scenario(name)
    if name == PATH:
        return _route(route)
    return dragon.coil_in() if name == 'coil_in' else dragon.turnaround()


def request_scenario(name, pitch, head_speed, dragon, route=None):
    """Return the scenario a request asks for: ``pitch`` (m), ``head_speed`` (m/s), 0 = own."""
    _check_scenario(name)
    if name == PATH:
        route = _route(route)
        if pitch != 0.0:
            raise ValueError('pitch must be 0 for the path scenario (a path has no pitch), '
                             'got %s' % shown(pitch))
        head_speed = HEAD_SPEED.or_default(head_speed, route.head_speed, label='head_speed')
        return route if head_speed == route.head_speed else route_scenario(
            route.route, head_speed, route.geometry)
    own_pitch = dragon.coil_in_pitch if name == 'coil_in' else dragon.turnaround_pitch
    pitch = _PITCH[name].or_default(pitch, own_pitch, label='pitch')
    head_speed = HEAD_SPEED.or_default(head_speed, dragon.head_speed, label='head_speed')
    factory = dragon.coil_in if name == 'coil_in' else dragon.turnaround
    return factory(pitch=pitch, head_speed=head_speed)


def scenario_window(name, t_start, t_end, route=None):
    """Return the playback window (s); 0 and 0 = the scenario's table window (ValueError)."""
    _check_scenario(name)
    if t_start == 0.0 and t_end == 0.0:
        return _route(route).t_default if name == PATH else DEFAULT_WINDOW[name]
    t_start = SCENARIO_TIME.check(t_start, 't_start')
    t_end = SCENARIO_TIME.check(t_end, 't_end')
    if not t_start < t_end:
        raise ValueError('need t_start < t_end, got [%r, %r]' % (t_start, t_end))
    return t_start, t_end


class Playback:
    """
    Scenario time (s) and played seconds (s) as functions of a driving clock's time (s).

    >>> playback = Playback((0.0, 10.0), scale=2.0, loop=False, now_s=0.0)
    >>> playback.at(3.0), playback.at(200.0)      # 2 s per s, then stopped at t1
    ((6.0, False, 6.0), (10.0, True, 10.0))

    Parameters
    ----------
    window : tuple of float
        (t0, t1), s.
    scale : float
        Scenario seconds per second of the driving clock (0: paused).
    loop, held : bool
        Wrap into the window instead of stopping at t1; stand still until ``release``.
    now_s : float
        The driving clock's time (s) now.

    """

    def __init__(self, window, scale, loop, now_s, held=False):
        self.loop = bool(loop)
        self._scale = float(scale)
        self._played_at_anchor, self._anchor_s, self._held = 0.0, float(now_s), True
        self._played_at_restart, self._window = 0.0, (0.0, math.inf)
        self.restart(window, now_s, held)

    def restart(self, window, now_s, held=False):
        """Play ``window`` (t0, t1) from t0 at ``now_s``; ``held``: not before ``release``."""
        self._played_at_anchor = self._played(now_s)
        self._anchor_s = float(now_s)
        self._played_at_restart = self._played_at_anchor
        self._window = (float(window[0]), float(window[1]))
        self._held = bool(held)

    def release(self, now_s):
        """End a hold: scenario time starts to run from t0 at ``now_s``."""
        self._anchor_s, self._held = float(now_s), False

    def set_scale(self, scale, now_s):
        """From ``now_s`` on, play ``scale`` scenario seconds per second (0 = pause)."""
        self._played_at_anchor = self._played(now_s)
        self._anchor_s, self._scale = float(now_s), float(scale)

    def _unclipped(self, now_s):
        if self._held:
            return self._played_at_anchor
        return self._played_at_anchor + self._scale * max(now_s - self._anchor_s, 0.0)

    def _played(self, now_s):
        span = self._window[1] - self._window[0]
        played = self._unclipped(now_s)
        return played if self.loop else min(played, self._played_at_restart + span)

    def at(self, now_s):
        """Return (scenario time s, whether playback has passed t1, played seconds s)."""
        played = self._unclipped(now_s)
        since = played - self._played_at_restart
        t0, t1 = self._window
        if since <= t1 - t0:
            return t0 + since, False, played
        if self.loop and t1 > t0:
            return t0 + math.fmod(since, t1 - t0), False, played
        return t1, True, self._played_at_restart + (t1 - t0)
