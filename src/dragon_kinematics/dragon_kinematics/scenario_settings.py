"""
The kinematics node's scenario settings, checked and turned into a scenario (pure, no rclpy).

The node plays one of the two scenarios of its ``Dragon``, 'coil_in' (problem 1) or 'turnaround'
(problem 4), or 'path': the last path a client sent (a ``route_motion.RouteScenario``, passed
in as ``route``). A playback window of 0..0 is the scenario's table window (0..300 s coil-in,
-100..100 s turnaround, the path from its first point to its last). A request (GetState,
GetStateTable) may ask for another pitch or head speed; a field left at 0 means the dragon's
own, any other value must lie in the range of ``inputs`` (the same as the dragon's parameter of
that name).

>>> scenario_window('turnaround', 0.0, 0.0)
(-100.0, 100.0)
>>> build_scenario('coil_in', Dragon()).pitch
0.55
>>> request_scenario('coil_in', 5e-324, 0.0, Dragon())
Traceback (most recent call last):
    ...
ValueError: pitch must be 0 (= 0.55 m) or in [0.05, 10] m, got 5e-324
"""

from . import contest
from .dragon import Dragon  # noqa: F401  (the doctests' dragon)
from .inputs import COIL_IN_PITCH, HEAD_SPEED, SCENARIO_TIME, TURNAROUND_PITCH
from .refusal import shown
from .scenarios import route_scenario

__all__ = ['DEFAULT_WINDOW', 'NO_PATH', 'PATH', 'SCENARIOS', 'build_scenario',
           'request_scenario', 'scenario_window']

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
