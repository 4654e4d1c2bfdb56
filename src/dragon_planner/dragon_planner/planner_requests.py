"""
What a planner request asks of the cores: the request's fields checked, defaults filled in.

A field left at zero (or empty) means the graph's dragon's value (``dragon_kinematics.dragon``:
the contest's unless the parameters say otherwise); any other value must lie in its range of
``dragon_kinematics.inputs``, the same range as the dragon parameter of that meaning. Each
function takes a request (any object with the fields of the ``dragon_msgs`` service request or
action goal) and the node's ``Dragon``, and returns the checked request: a frozen dataclass
carrying by name the fields its core call takes (the node passes them to the core by name, so
a field renamed on either side fails at once), or raises ValueError naming the request's field
and the rule. No rclpy here. The turnaround's request is checked in
``turnaround_requests``.

>>> from types import SimpleNamespace
>>> from dragon_kinematics.dragon import Dragon
>>> checked = coil_in_limit_args(SimpleNamespace(pitch=0.0, head_speed=2.0), Dragon())
>>> checked.pitch, checked.head_speed
(0.55, 2.0)
"""

from dataclasses import dataclass, replace

from dragon_kinematics import contest
from dragon_kinematics.arguments import shown
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.inputs import COIL_IN_PITCH, HEAD_SPEED, PITCH, PITCH_TOLERANCE
from dragon_kinematics.inputs import SCENARIO_TIME, SPEED_LIMIT, TURNAROUND_PITCH
from dragon_kinematics.inputs import TURNAROUND_RADIUS, WINDOW_SPAN
from dragon_kinematics.route import Route
from dragon_kinematics.route_request import route_from_request
from dragon_kinematics.turnaround_shape import TurnaroundShape

from .pitch_search import DEFAULT_BRACKET, METHODS

__all__ = ['coil_in_limit_args', 'CoilInLimitRequest', 'first_contact_args', 'FirstContactRequest',
           'max_head_speed_args', 'MaxHeadSpeedRequest', 'path_head_speed_args',
           'PathHeadSpeedRequest', 'search_pitch_args', 'SearchPitchRequest']

DEFAULT_METHOD = METHODS[0]   # 'illinois'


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


def _interval(request, low_name, high_name, default, limits):
    """
    Return (low, high) of two request fields: both 0, ``default``; else each in ``limits``.

    ``limits``: the ``dragon_kinematics.inputs.Quantity`` both fields lie in. Raises ValueError
    naming the field out of its range, or both fields when not low < high.
    """
    low, high = getattr(request, low_name), getattr(request, high_name)
    if low == 0.0 and high == 0.0:
        low, high = default
    else:
        low = limits.check(low, low_name)
        high = limits.check(high, high_name)
    if not low < high:
        raise ValueError('need %s < %s, got [%r, %r]' % (low_name, high_name, low, high))
    return low, high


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
    low, high = _interval(request, 'pitch_min', 'pitch_max', DEFAULT_BRACKET, PITCH)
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
    t_start, t_end = _interval(request, 't_start', 't_end', contest.TURNAROUND_WINDOW_S,
                               SCENARIO_TIME)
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
    return _route_request(FirstContactRequest, request, dragon, 'head_speed', HEAD_SPEED)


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
    return _route_request(PathHeadSpeedRequest, request, dragon, 'speed_limit', SPEED_LIMIT)


def _route_request(kind, request, dragon, name, quantity):
    """
    Return the ``kind`` of a route request: its path, and its field ``name`` in ``quantity``.

    The field left at 0 is the dragon's attribute ``name``. It is checked first: its refusal
    does not wait for the path's checks.
    """
    value = quantity.or_default(getattr(request, name), getattr(dragon, name), label=name)
    return kind(route=route_from_request(request.path, request.pieces), geometry=dragon.geometry,
                **{name: value})
