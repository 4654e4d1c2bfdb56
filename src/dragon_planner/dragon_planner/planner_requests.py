"""
What a planner request asks of the cores: the request's fields checked, defaults filled in.

A field left at zero (or empty) means the contest's value (``dragon_kinematics.contest``); every
value must also lie in a range inside which each computation ends in seconds. Each function
takes a request (any object with the fields of the ``dragon_msgs`` service request or action
goal) and returns the keyword arguments of the core call, or raises ValueError naming the field
and the rule. No rclpy here.
"""

import math

from dragon_kinematics import contest
from dragon_kinematics.refusal import shown

from .pitch_search import DEFAULT_BRACKET, METHODS

__all__ = ['coil_in_limit_args', 'max_head_speed_args', 'search_pitch_args',
           'turnaround_args']

# Requests outside these ranges are refused: inside them every computation ends in seconds.
PITCH_RANGE_M = (0.05, 10.0)
HEAD_SPEED_RANGE_M_S = (1e-3, 100.0)
RADIUS_RANGE_M = (0.5, 100.0)
RATIO_RANGE = (0.05, 20.0)
SPEED_LIMIT_RANGE_M_S = (1e-3, 1000.0)
MAX_WINDOW_S = 2000.0
# One generation must fit a time bound: a design is checked over the whole motion (~0.1-3 s).
MAX_POPULATION = 1000
MAX_GENERATIONS = 100000
MIN_TOLERANCE_M = 1e-12
DEFAULT_TOLERANCE_M = 1e-6
DEFAULT_METHOD = METHODS[0]   # 'illinois'


def _finite(**values):
    """Raise ValueError naming the first field that is NaN or infinite."""
    for name, value in values.items():
        if not math.isfinite(value):
            raise ValueError('%s must be finite, got %r' % (name, value))


def _non_negative(**values):
    _finite(**values)
    for name, value in values.items():
        if value < 0.0:
            raise ValueError('%s must be >= 0 (0 = default), got %r' % (name, value))


def _within(name, value, bounds, unit):
    """Return ``value``; raise ValueError unless it lies in the closed interval ``bounds``."""
    low, high = bounds
    if not low <= value <= high:
        raise ValueError('%s must be in [%g, %g] %s, got %r' % (name, low, high, unit, value))
    return value


def _field(request, name, default, bounds, unit):
    """Return the field ``name`` of ``request`` (0 = ``default``) checked against ``bounds``."""
    value = getattr(request, name)
    return _within(name, value if value != 0 else default, bounds, unit)


def search_pitch_args(request):
    """Keyword arguments of ``search_pitch`` for a SearchPitch request."""
    _non_negative(pitch_min=request.pitch_min, pitch_max=request.pitch_max,
                  tolerance=request.tolerance, turnaround_radius=request.turnaround_radius)
    if request.pitch_min == 0.0 and request.pitch_max == 0.0:
        low, high = DEFAULT_BRACKET
    else:
        low, high = request.pitch_min, request.pitch_max
    if not low < high:
        raise ValueError('need pitch_min < pitch_max, got [%r, %r]' % (low, high))
    _within('pitch_min', low, PITCH_RANGE_M, 'm')
    _within('pitch_max', high, PITCH_RANGE_M, 'm')
    method = request.method or DEFAULT_METHOD
    args = {'pitch_min': low, 'pitch_max': high,
            'tolerance': _field(request, 'tolerance', DEFAULT_TOLERANCE_M,
                                (MIN_TOLERANCE_M, high - low), 'm'),
            'turnaround_radius': _field(request, 'turnaround_radius',
                                        contest.TURNAROUND_RADIUS_M, RADIUS_RANGE_M, 'm'),
            'method': method}
    if method not in METHODS:
        raise ValueError('method must be one of %s, got %s' % (', '.join(METHODS),
                                                               shown(method)))
    return args


def turnaround_args(request, population, generations):
    """
    Keyword arguments of ``plan_turnaround`` for a PlanTurnaround request or GA goal.

    ``population`` and ``generations`` are the node's defaults for fields left at 0.
    """
    _non_negative(pitch=request.pitch, turnaround_radius=request.turnaround_radius,
                  radius_ratio=request.radius_ratio)
    population = request.population or population
    if not 2 <= population <= MAX_POPULATION:
        raise ValueError('population must be in [2, %d], got %d' % (MAX_POPULATION, population))
    generations = request.generations or generations
    if generations > MAX_GENERATIONS:
        raise ValueError('generations must be at most %d, got %d'
                         % (MAX_GENERATIONS, generations))
    return {'pitch': _field(request, 'pitch', contest.TURNAROUND_PITCH_M, PITCH_RANGE_M, 'm'),
            'turnaround_radius': _field(request, 'turnaround_radius',
                                        contest.TURNAROUND_RADIUS_M, RADIUS_RANGE_M, 'm'),
            'radius_ratio': _field(request, 'radius_ratio', contest.RADIUS_RATIO, RATIO_RANGE,
                                   ''),
            'population': population, 'generations': generations, 'seed': request.seed}


def coil_in_limit_args(request):
    """Keyword arguments of ``coil_in_limit`` for a CoilInLimit request."""
    _non_negative(pitch=request.pitch, head_speed=request.head_speed)
    return {'pitch': _field(request, 'pitch', contest.COIL_IN_PITCH_M, PITCH_RANGE_M, 'm'),
            'head_speed': _field(request, 'head_speed', contest.HEAD_SPEED_M_S,
                                 HEAD_SPEED_RANGE_M_S, 'm/s')}


def max_head_speed_args(request):
    """Keyword arguments of ``max_head_speed`` for a MaxHeadSpeed request."""
    _finite(pitch=request.pitch, turnaround_radius=request.turnaround_radius,
            speed_limit=request.speed_limit, t_start=request.t_start, t_end=request.t_end)
    _non_negative(pitch=request.pitch, turnaround_radius=request.turnaround_radius,
                  speed_limit=request.speed_limit)
    if request.t_start == 0.0 and request.t_end == 0.0:
        t_start, t_end = contest.TURNAROUND_WINDOW_S
    else:
        t_start, t_end = request.t_start, request.t_end
    if not t_start < t_end:
        raise ValueError('need t_start < t_end, got [%r, %r]' % (t_start, t_end))
    if t_end - t_start > MAX_WINDOW_S:
        raise ValueError('the window may span at most %g s, got %g s'
                         % (MAX_WINDOW_S, t_end - t_start))
    return {'pitch': _field(request, 'pitch', contest.TURNAROUND_PITCH_M, PITCH_RANGE_M, 'm'),
            'turnaround_radius': _field(request, 'turnaround_radius',
                                        contest.TURNAROUND_RADIUS_M, RADIUS_RANGE_M, 'm'),
            'speed_limit': _field(request, 'speed_limit', contest.SPEED_LIMIT_M_S,
                                  SPEED_LIMIT_RANGE_M_S, 'm/s'),
            't_start': t_start, 't_end': t_end}
