"""
What a planner request asks of the cores: the request's fields checked, defaults filled in.

A field left at zero (or empty) means the graph's dragon's value (``dragon_kinematics.dragon``:
the contest's unless the parameters say otherwise); any other value must lie in its range of
``dragon_kinematics.inputs``, the same range as the dragon parameter of that meaning. Each
function takes a request (any object with the fields of the ``dragon_msgs`` service request or
action goal) and the node's ``Dragon``, and returns the checked request: a frozen dataclass
carrying by name the fields its core call takes (the node passes them to the core by name, so
a field renamed on either side fails at once), or raises ValueError naming the request's field
and the rule. No rclpy here.

>>> from types import SimpleNamespace
>>> from dragon_kinematics.dragon import Dragon
>>> checked = coil_in_limit_args(SimpleNamespace(pitch=0.0, head_speed=2.0), Dragon())
>>> checked.pitch, checked.head_speed
(0.55, 2.0)
"""

from dataclasses import dataclass, replace
import math
import numbers

from dragon_kinematics import contest
from dragon_kinematics.arguments import positive, shown
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.inputs import COIL_IN_PITCH, GA_GENERATIONS, GA_POPULATION, HEAD_SPEED
from dragon_kinematics.inputs import PITCH, PITCH_TOLERANCE, RADIUS_RATIO, SCENARIO_TIME
from dragon_kinematics.inputs import SPEED_LIMIT, TURNAROUND_PITCH, TURNAROUND_RADIUS
from dragon_kinematics.inputs import WINDOW_SPAN
from dragon_kinematics.route import Route
from dragon_kinematics.route_request import route_from_request
from dragon_kinematics.turnaround_shape import default_sweeps, TurnaroundShape

from .genetic import GAConfig
from .pitch_search import DEFAULT_BRACKET, METHODS
from .turnaround_design import FITNESS_WINDOW, PENALTY_WEIGHT

__all__ = ['coil_in_limit_args', 'CoilInLimitRequest', 'first_contact_args', 'FirstContactRequest',
           'max_head_speed_args', 'MaxHeadSpeedRequest', 'path_head_speed_args',
           'PathHeadSpeedRequest', 'search_pitch_args', 'SearchPitchRequest', 'turnaround_args',
           'TurnaroundRequest', 'MAX_GENERATIONS', 'MAX_POPULATION']

MAX_POPULATION = GA_POPULATION.high
MAX_GENERATIONS = GA_GENERATIONS.high
DEFAULT_METHOD = METHODS[0]   # 'illinois'
#: The GA's default range of each radius ratio, widened to hold the requested ones.
DEFAULT_RATIO_BOUNDS = (1.0, 3.0)


@dataclass(frozen=True)
class SearchPitchRequest:
    """
    A checked ``search_pitch`` request: the arguments of ``pitch_search.search_pitch``.

    Parameters
    ----------
    pitch_min, pitch_max : float
        The bracket (m).
    tolerance : float
        Width (m) of the final bracket.
    turnaround_radius : float
        Radius (m) of the circle the head must reach without contact.
    method : str
        One of ``pitch_search.METHODS``.
    geometry : BenchGeometry
        The benches.
    theta0 : float
        Polar angle (rad) of the head front handle at t = 0.

    """

    pitch_min: float
    pitch_max: float
    tolerance: float
    turnaround_radius: float
    method: str
    geometry: BenchGeometry
    theta0: float


@dataclass(frozen=True)
class CoilInLimitRequest:
    """
    A checked ``coil_in_limit`` request: the arguments of ``contact_search.coil_in_limit``.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    head_speed : float
        Head speed (m/s).
    geometry : BenchGeometry
        The benches.
    theta0 : float
        Polar angle (rad) of the head front handle at t = 0.

    """

    pitch: float
    head_speed: float
    geometry: BenchGeometry
    theta0: float


@dataclass(frozen=True)
class MaxHeadSpeedRequest:
    """
    A checked ``max_head_speed`` request: the arguments of ``head_speed.max_head_speed``.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius (m) of the turnaround circle.
    speed_limit : float
        Largest speed (m/s) allowed for any handle.
    t_start, t_end : float
        The window (s), t_start < t_end.
    shape : TurnaroundShape
        The dragon's own shape, entering at ``turnaround_radius``.
    geometry : BenchGeometry
        The benches.

    """

    pitch: float
    turnaround_radius: float
    speed_limit: float
    t_start: float
    t_end: float
    shape: TurnaroundShape
    geometry: BenchGeometry


@dataclass(frozen=True)
class FirstContactRequest:
    """
    A checked ``first_contact`` request: the client's path, its head speed, the benches.

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The client's path.
    head_speed : float
        Head speed (m/s).
    geometry : BenchGeometry
        The benches.

    """

    route: Route
    head_speed: float
    geometry: BenchGeometry


@dataclass(frozen=True)
class PathHeadSpeedRequest:
    """
    A checked ``path_head_speed`` request: the arguments of ``max_head_speed_on_route``.

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The client's path.
    speed_limit : float
        Largest speed (m/s) allowed for any handle.
    geometry : BenchGeometry
        The benches.

    """

    route: Route
    speed_limit: float
    geometry: BenchGeometry


def search_pitch_args(request, dragon):
    """
    Return the ``SearchPitchRequest`` of a SearchPitch request.

    Parameters
    ----------
    request
        A SearchPitch request: its fields (0: the dragon's value).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.

    Returns
    -------
    SearchPitchRequest

    Raises
    ------
    ValueError
        A field out of its range, named.

    """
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
    return SearchPitchRequest(pitch_min=low, pitch_max=high, tolerance=tolerance,
                              turnaround_radius=radius, method=method,
                              geometry=dragon.geometry, theta0=dragon.start_angle)


def turnaround_args(request, dragon, population, generations):
    """
    Return the ``TurnaroundRequest`` of a PlanTurnaround request or GA goal.

    The shape is ``radius_ratios`` when given, else two arcs of R1 / R2 = ``radius_ratio``;
    both left empty (0), it is the dragon's own (``Dragon.shape()``), whatever its number of
    arcs.

    Parameters
    ----------
    request
        The request or goal: its fields (0: the dragon's value).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.
    population, generations : int
        The node's defaults for the fields left at 0.

    Returns
    -------
    TurnaroundRequest

    Raises
    ------
    ValueError
        A field out of its range, named.

    """
    ratios, weights = _requested_arcs(request, dragon.shape())
    return turnaround_request(
        pitch=TURNAROUND_PITCH.or_default(request.pitch, dragon.turnaround_pitch,
                                          label='pitch'),
        turnaround_radius=TURNAROUND_RADIUS.or_default(
            request.turnaround_radius, dragon.turnaround_radius, label='turnaround_radius'),
        radius_ratios=ratios, sweep_weights=weights,
        population=GA_POPULATION.or_default(request.population, population, label='population'),
        generations=GA_GENERATIONS.or_default(request.generations, generations,
                                              label='generations'),
        seed=int(request.seed), geometry=dragon.geometry)


def _requested_arcs(request, own):
    """
    Return the request's (radius_ratios, sweep_weights); fields left empty: the shape ``own``.

    ``radius_ratio`` (R1 / R2) is checked whether or not ``radius_ratios`` is given; its 0
    means R1 / R2 of ``own``, and then ``own``'s ratios and (unless given) its sweeps.
    """
    first = own.radii[0] / own.radii[1]
    ratio = RADIUS_RATIO.or_default(request.radius_ratio, first, label='radius_ratio')
    weights = tuple(request.sweep_weights)
    if len(request.radius_ratios):
        return tuple(RADIUS_RATIO.check(k, 'radius_ratios[%d]' % i)
                     for i, k in enumerate(request.radius_ratios)), weights
    if request.radius_ratio:
        return (ratio,), weights
    return own.radius_ratios, weights or own.sweep_weights


@dataclass(frozen=True)
class TurnaroundRequest:
    """
    A checked ``plan_turnaround`` request: floats, (low, high) bounds, the GA settings.

    Made by ``turnaround_request`` (which checks them) or ``turnaround_args``.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius (m) of the turnaround circle.
    radius_ratios, sweep_weights : tuple
        The requested shape's arcs (``TurnaroundShape``).
    entry_bounds : tuple
        (low, high) of the entry radius (m): the search box.
    ratio_bounds : tuple
        (low, high) of every radius ratio: the search box.
    penalty_weight : float
        Weight of a design's infeasibility in its fitness.
    window : tuple
        (start, end) of the fitness window (s).
    seed : int
        The GA's random seed.
    config : GAConfig
        The GA's settings.
    geometry : BenchGeometry
        The benches.

    """

    pitch: float
    turnaround_radius: float
    radius_ratios: tuple
    sweep_weights: tuple
    entry_bounds: tuple
    ratio_bounds: tuple
    penalty_weight: float
    window: tuple
    seed: int
    config: GAConfig
    geometry: BenchGeometry

    @property
    def requested(self):
        """Return the requested design's genome: (upper entry bound m, ratios...)."""
        return (self.entry_bounds[1],) + self.radius_ratios

    @property
    def ratio_free(self):
        """Whether every design has the closed-form length: two arcs, the default sweeps."""
        return len(self.radius_ratios) == 1 and self.sweep_weights == default_sweeps(2)

    @property
    def genome_bounds(self):
        """Return (lower, upper) of the GA's genome: entry radius, then each ratio."""
        n = len(self.radius_ratios)
        return ([self.entry_bounds[0]] + [self.ratio_bounds[0]] * n,
                [self.entry_bounds[1]] + [self.ratio_bounds[1]] * n)


def _bounds(name, bounds, upper_limit=math.inf):
    try:
        lo, hi = (float(x) for x in bounds)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a pair of numbers, got {bounds!r}') from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f'{name} must be finite, got {bounds!r}')
    if not 0.0 < lo <= hi:
        raise ValueError(f'{name} must satisfy 0 < low <= high, got {bounds!r}')
    if hi > upper_limit:
        raise ValueError(f'{name} upper end {hi} exceeds {upper_limit}')
    return lo, hi


def _window(window):
    try:
        t0, t1 = (float(x) for x in window)
    except (TypeError, ValueError):
        raise ValueError(f'window must be a pair of times, got {window!r}') from None
    if not (math.isfinite(t0) and math.isfinite(t1)) or not t0 < t1:
        raise ValueError(f'window must be finite with start < end, got {window!r}')
    return t0, t1


def _ratio_range(ratios, ratio_bounds):
    """Return the GA's range of every ratio, which always holds the requested ones."""
    if ratio_bounds is None:
        return (min(DEFAULT_RATIO_BOUNDS[0], *ratios), max(DEFAULT_RATIO_BOUNDS[1], *ratios))
    low, high = _bounds('ratio_bounds', ratio_bounds)
    if not all(low <= k <= high for k in ratios):
        raise ValueError(f'radius_ratios {ratios!r} lie outside ratio_bounds [{low!r}, '
                         f'{high!r}]: the requested design must be one the GA can keep')
    return low, high


def turnaround_request(pitch=contest.TURNAROUND_PITCH_M,
                       turnaround_radius=contest.TURNAROUND_RADIUS_M,
                       radius_ratio=contest.RADIUS_RATIO, radius_ratios=None, sweep_weights=(),
                       population=8, generations=8, seed=0, entry_bounds=None,
                       ratio_bounds=None, penalty_weight=PENALTY_WEIGHT, window=FITNESS_WINDOW,
                       config=None, geometry=BenchGeometry()):
    """
    Check ``plan_turnaround``'s arguments: a ``TurnaroundRequest`` (ValueError naming the first).

    ``radius_ratios`` (R_i / R_n of n arcs) default to (``radius_ratio``,): two arcs;
    ``entry_bounds`` to (R, R): the tangent points on the circle; ``ratio_bounds`` to
    DEFAULT_RATIO_BOUNDS widened to the requested ratios.

    >>> turnaround_request(radius_ratios=(2.0, 3.0)).genome_bounds
    ([4.5, 1.0, 1.0], [4.5, 3.0, 3.0])
    >>> turnaround_request(radius_ratio=2.0, ratio_bounds=(2.5, 3.0))
    Traceback (most recent call last):
        ...
    ValueError: radius_ratios (2.0,) lie outside ratio_bounds [2.5, 3.0]: the requested \
design must be one the GA can keep
    """
    pitch = positive('pitch', pitch)
    turnaround_radius = positive('turnaround_radius', turnaround_radius)
    ratios = (radius_ratio,) if radius_ratios is None else tuple(radius_ratios)
    shape = TurnaroundShape(turnaround_radius, ratios, tuple(sweep_weights))
    if entry_bounds is None:
        entry_bounds = (turnaround_radius, turnaround_radius)
    entry_bounds = _bounds('entry_bounds', entry_bounds, turnaround_radius)
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f'seed must be a non-negative integer, got {seed!r}')
    if config is None:
        config = GAConfig.for_population(population, generations, patience=3)
    config.validate()
    return TurnaroundRequest(pitch, turnaround_radius, shape.radius_ratios, shape.sweep_weights,
                             entry_bounds, _ratio_range(shape.radius_ratios, ratio_bounds),
                             positive('penalty_weight', penalty_weight), _window(window),
                             int(seed), config, geometry.validate())


def coil_in_limit_args(request, dragon):
    """
    Return the ``CoilInLimitRequest`` of a CoilInLimit request.

    Parameters
    ----------
    request
        A CoilInLimit request: its fields (0: the dragon's value).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.

    Returns
    -------
    CoilInLimitRequest

    Raises
    ------
    ValueError
        A field out of its range, named.

    """
    return CoilInLimitRequest(
        pitch=COIL_IN_PITCH.or_default(request.pitch, dragon.coil_in_pitch, label='pitch'),
        head_speed=HEAD_SPEED.or_default(request.head_speed, dragon.head_speed,
                                         label='head_speed'),
        geometry=dragon.geometry, theta0=dragon.start_angle)


def max_head_speed_args(request, dragon):
    """
    Return the ``MaxHeadSpeedRequest`` of a MaxHeadSpeed request.

    The turnaround is the dragon's own shape (``Dragon.shape()``) entering at the requested
    circle: ``shape``, whatever its number of arcs.

    Parameters
    ----------
    request
        A MaxHeadSpeed request: its fields (0: the dragon's value).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.

    Returns
    -------
    MaxHeadSpeedRequest

    Raises
    ------
    ValueError
        A field out of its range, named.

    """
    if request.t_start == 0.0 and request.t_end == 0.0:
        t_start, t_end = contest.TURNAROUND_WINDOW_S
    else:
        t_start = SCENARIO_TIME.check(request.t_start, 't_start')
        t_end = SCENARIO_TIME.check(request.t_end, 't_end')
    if not t_start < t_end:
        raise ValueError('need t_start < t_end, got [%r, %r]' % (t_start, t_end))
    WINDOW_SPAN.check(t_end - t_start, 't_end - t_start')
    pitch = TURNAROUND_PITCH.or_default(request.pitch, dragon.turnaround_pitch, label='pitch')
    radius = TURNAROUND_RADIUS.or_default(request.turnaround_radius, dragon.turnaround_radius,
                                          label='turnaround_radius')
    return MaxHeadSpeedRequest(
        pitch=pitch, turnaround_radius=radius,
        speed_limit=SPEED_LIMIT.or_default(request.speed_limit, dragon.speed_limit,
                                           label='speed_limit'),
        t_start=t_start, t_end=t_end, shape=replace(dragon.shape(), entry_radius=radius),
        geometry=dragon.geometry)


def first_contact_args(request, dragon):
    """
    Return the ``FirstContactRequest`` of a FirstContact request.

    Parameters
    ----------
    request
        A FirstContact request: ``path``, ``pieces`` and ``head_speed`` (0: the dragon's).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.

    Returns
    -------
    FirstContactRequest

    Raises
    ------
    ValueError
        A field out of its range, or a path that is no route, named.

    """
    # The speed is checked first: its refusal does not wait for the path's checks.
    head_speed = HEAD_SPEED.or_default(request.head_speed, dragon.head_speed,
                                       label='head_speed')
    return FirstContactRequest(route=route_from_request(request.path, request.pieces),
                               head_speed=head_speed, geometry=dragon.geometry)


def path_head_speed_args(request, dragon):
    """
    Return the ``PathHeadSpeedRequest`` of a PathHeadSpeed request.

    Parameters
    ----------
    request
        A PathHeadSpeed request: ``path``, ``pieces`` and ``speed_limit`` (0: the dragon's).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.

    Returns
    -------
    PathHeadSpeedRequest

    Raises
    ------
    ValueError
        A field out of its range, or a path that is no route, named.

    """
    speed_limit = SPEED_LIMIT.or_default(request.speed_limit, dragon.speed_limit,
                                         label='speed_limit')
    return PathHeadSpeedRequest(route=route_from_request(request.path, request.pieces),
                                speed_limit=speed_limit, geometry=dragon.geometry)
