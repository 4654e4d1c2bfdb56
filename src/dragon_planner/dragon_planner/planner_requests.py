"""
What a planner request asks of the cores: the request's fields checked, defaults filled in.

A field left at zero (or empty) means the graph's dragon's value (``dragon_kinematics.dragon``:
the contest's unless the parameters say otherwise); any other value must lie in its range of
``dragon_kinematics.inputs``, the same range as the dragon parameter of that meaning. Each
function takes a request (any object with the fields of the ``dragon_msgs`` service request or
action goal) and the node's ``Dragon``, and returns the keyword arguments of the core call, or
raises ValueError naming the request's field and the rule. No rclpy here.

>>> from types import SimpleNamespace
>>> from dragon_kinematics.dragon import Dragon
>>> args = coil_in_limit_args(SimpleNamespace(pitch=0.0, head_speed=2.0), Dragon())
>>> args['pitch'], args['head_speed']
(0.55, 2.0)
"""

from dragon_kinematics import contest
from dragon_kinematics.inputs import COIL_IN_PITCH, GA_GENERATIONS, GA_POPULATION, HEAD_SPEED
from dragon_kinematics.inputs import PITCH, PITCH_TOLERANCE, RADIUS_RATIO, SCENARIO_TIME
from dragon_kinematics.inputs import SPEED_LIMIT, TURNAROUND_PITCH, TURNAROUND_RADIUS
from dragon_kinematics.inputs import WINDOW_SPAN
from dragon_kinematics.refusal import shown

from .pitch_search import DEFAULT_BRACKET, METHODS

__all__ = ['coil_in_limit_args', 'max_head_speed_args', 'search_pitch_args',
           'turnaround_args', 'MAX_GENERATIONS', 'MAX_POPULATION']

MAX_POPULATION = GA_POPULATION.high
MAX_GENERATIONS = GA_GENERATIONS.high
DEFAULT_METHOD = METHODS[0]   # 'illinois'


def search_pitch_args(request, dragon):
    """Keyword arguments of ``search_pitch`` for a SearchPitch request."""
    if request.pitch_min == 0.0 and request.pitch_max == 0.0:
        low, high = DEFAULT_BRACKET
    else:
        low = PITCH.check(request.pitch_min, 'pitch_min')
        high = PITCH.check(request.pitch_max, 'pitch_max')
    if not low < high:
        raise ValueError('need pitch_min < pitch_max, got [%r, %r]' % (low, high))
    tolerance = PITCH_TOLERANCE.or_default(request.tolerance, label='tolerance')
    if tolerance > high - low:
        raise ValueError('tolerance must be at most the bracket width %g m, got %r'
                         % (high - low, tolerance))
    radius = TURNAROUND_RADIUS.or_default(request.turnaround_radius, dragon.turnaround_radius,
                                          label='turnaround_radius')
    method = request.method or DEFAULT_METHOD
    if method not in METHODS:
        raise ValueError('method must be one of %s, got %s' % (', '.join(METHODS),
                                                               shown(method)))
    return {'pitch_min': low, 'pitch_max': high, 'tolerance': tolerance,
            'turnaround_radius': radius, 'method': method, 'geometry': dragon.geometry,
            'theta0': dragon.start_angle}


def turnaround_args(request, dragon, population, generations):
    """
    Keyword arguments of ``plan_turnaround`` for a PlanTurnaround request or GA goal.

    ``population`` and ``generations`` are the node's defaults for fields left at 0.
    """
    return {
        'pitch': TURNAROUND_PITCH.or_default(request.pitch, dragon.turnaround_pitch,
                                             label='pitch'),
        'turnaround_radius': TURNAROUND_RADIUS.or_default(
            request.turnaround_radius, dragon.turnaround_radius, label='turnaround_radius'),
        'radius_ratio': RADIUS_RATIO.or_default(request.radius_ratio, dragon.radius_ratio,
                                                label='radius_ratio'),
        'population': GA_POPULATION.or_default(request.population, population,
                                               label='population'),
        'generations': GA_GENERATIONS.or_default(request.generations, generations,
                                                 label='generations'),
        'seed': int(request.seed), 'geometry': dragon.geometry}


def coil_in_limit_args(request, dragon):
    """Keyword arguments of ``coil_in_limit`` for a CoilInLimit request."""
    return {'pitch': COIL_IN_PITCH.or_default(request.pitch, dragon.coil_in_pitch,
                                              label='pitch'),
            'head_speed': HEAD_SPEED.or_default(request.head_speed, dragon.head_speed,
                                                label='head_speed'),
            'geometry': dragon.geometry, 'theta0': dragon.start_angle}


def max_head_speed_args(request, dragon):
    """Keyword arguments of ``max_head_speed`` for a MaxHeadSpeed request."""
    if request.t_start == 0.0 and request.t_end == 0.0:
        t_start, t_end = contest.TURNAROUND_WINDOW_S
    else:
        t_start = SCENARIO_TIME.check(request.t_start, 't_start')
        t_end = SCENARIO_TIME.check(request.t_end, 't_end')
    if not t_start < t_end:
        raise ValueError('need t_start < t_end, got [%r, %r]' % (t_start, t_end))
    WINDOW_SPAN.check(t_end - t_start, 't_end - t_start')
    return {'pitch': TURNAROUND_PITCH.or_default(request.pitch, dragon.turnaround_pitch,
                                                 label='pitch'),
            'turnaround_radius': TURNAROUND_RADIUS.or_default(
                request.turnaround_radius, dragon.turnaround_radius, label='turnaround_radius'),
            'speed_limit': SPEED_LIMIT.or_default(request.speed_limit, dragon.speed_limit,
                                                  label='speed_limit'),
            't_start': t_start, 't_end': t_end, 'radius_ratio': dragon.radius_ratio,
            'geometry': dragon.geometry}
