"""
What the kinematics node plays, and when: its scenario settings and the playback clock (no rclpy).

Which scenario. The node plays one of the two scenarios of its ``Dragon``, 'coil_in' (problem
1) or 'turnaround' (problem 4), or 'path': the last path a client sent (a
``scenarios.Scenario``, passed in as ``route``). A playback window of 0..0 is the scenario's
table window (0..300 s coil-in, -100..100 s turnaround, the path from its first point to its
last). A request (GetState, GetStateTable) may ask for another pitch or head speed; a field
left at 0 means the dragon's own, any other value must lie in the range of ``inputs``.

>>> scenario_window('turnaround', 0.0, 0.0)
(-100.0, 100.0)
>>> build_scenario('coil_in', Dragon()).pitch
0.55
>>> request_scenario('coil_in', 5e-324, 0.0, Dragon())
Traceback (most recent call last):
    ...
ValueError: pitch must be 0 (= 0.55 m) or in [0.05, 10] m, got 5e-324

When (``Playback``). Two clocks come out of one count, the scenario seconds *played*: it grows
by ``scale`` seconds per second of the driving clock (the node clock, or a steady clock when
the node publishes /clock), stands still while held, while paused (``scale`` 0) and after the
end of a playback that does not loop, and never goes back. The scenario time is ``t0`` plus
what was played since the last restart (wrapped into the window when looping); ``played_s``
itself is what the node publishes on /clock, a ROS time that is monotone and never negative
(the turnaround window starts at -100 s) and equals the scenario time as long as a playback
that starts at t = 0 is not restarted.

>>> p = Playback((0.0, 10.0), scale=2.0, loop=False, now_s=0.0)
>>> p.at(3.0)
(6.0, False, 6.0)
>>> p.set_scale(0.0, now_s=3.0); p.at(100.0)      # paused
(6.0, False, 6.0)
>>> p.set_scale(1.0, now_s=100.0); p.at(103.0)    # resumed where it stood
(9.0, False, 9.0)
>>> p.at(200.0)                                    # past the end: both stop
(10.0, True, 10.0)
>>> p.restart((0.0, 10.0), now_s=200.0); p.at(201.0)
(1.0, False, 11.0)
"""

import math

from . import contest
from .arguments import shown
from .dragon import Dragon  # noqa: F401  (the doctests' dragon)
from .inputs import COIL_IN_PITCH, HEAD_SPEED, SCENARIO_TIME, TURNAROUND_PITCH
from .scenarios import route_scenario

__all__ = ['build_scenario', 'DEFAULT_WINDOW', 'NO_PATH', 'PATH', 'Playback',
           'request_scenario', 'SCENARIOS', 'scenario_window']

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
    """Return the scenario ``name`` of ``dragon`` (a ``Dragon``), at its pitch and head speed."""
    _check_scenario(name)
    if name == PATH:
        return _route(route)
    return dragon.coil_in() if name == 'coil_in' else dragon.turnaround()


def request_scenario(name, pitch, head_speed, dragon, route=None):
    """
    Return the scenario a request asks for: ``pitch`` (m) and ``head_speed`` (m/s), 0 = own.

    Raises ValueError naming the field for an unknown scenario or a value out of its range
    (the path has no pitch: 0 only).
    """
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
    """Return the playback window (s); 0 and 0 = the scenario's default window."""
    _check_scenario(name)
    if t_start == 0.0 and t_end == 0.0:
        return _route(route).t_default if name == PATH else DEFAULT_WINDOW[name]
    t_start = SCENARIO_TIME.check(t_start, 't_start')
    t_end = SCENARIO_TIME.check(t_end, 't_end')
    if not t_start < t_end:
        raise ValueError('need t_start < t_end, got [%r, %r]' % (t_start, t_end))
    return t_start, t_end


class Playback:
    """Scenario time (s) and played seconds (s) as functions of a driving clock's time (s)."""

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
