"""
A head moving along a route at constant speed, and the contest's routes built in one place.

A ``Scenario`` ties a ``route.Route``, the head speed and the bench geometry together:
``state(times)`` places the whole chain at each time and returns positions, velocities,
speeds, segments (the piece each handle is on) and bench yaws as a ``ChainState``. The head is
at s_head0 + head_speed t, held at the route's end once it gets there (every speed 0 from
then on). ``coil_in`` and ``turnaround`` build the contest's scenarios (the coil-in spiral from
infinity to the centre; the spiral, the turnaround's arcs and the coil-out spiral);
``route_scenario`` a path of your own, from its first point at t = 0. Units: s, m, m/s, rad.
"""

from dataclasses import dataclass
import functools
import math
from typing import Optional, Tuple

import numpy as np

from . import contest, spiral
from .bench import BenchGeometry
from .chain import place_chain, speeds_and_links
from .inputs import HEAD_SPEED, PITCH, START_ANGLE
from .pieces import ArcSpec, SpiralSpec
from .route import Route
from .turnaround_shape import turnaround_curve, TurnaroundCurve, TurnaroundShape

__all__ = ['ChainState', 'coil_in', 'coil_in_route', 'route_scenario', 'Scenario',
           'SEGMENT_SATURATION', 'turnaround', 'turnaround_route']

#: The largest piece index a ChainState's uint8 ``segments`` can hold (higher ones read 255).
SEGMENT_SATURATION = 255


@dataclass(frozen=True, eq=False)
class ChainState:
    """
    The chain at T times; H = n_handles, B = n_benches = H - 1.

    times (T,) s; s (H, T) route arc length of each handle (m); positions (H, T, 2) m;
    velocities (H, T, 2) m/s; speeds (H, T) m/s, >= 0; segments (H, T) uint8: the piece each
    handle is on (on the turnaround 0 = coil-in, 1 .. n = the arcs, n + 1 = coil-out; 255 for
    255 and beyond); bench_yaw (B, T) rad in [-pi, pi]: yaw of bench k = polar angle of the
    direction from its rear handle k+1 to its front handle k (the bench's heading).

    The contest's 224 handles (223 benches) at two times of the coil-in:

    >>> state = coil_in().state([0.0, 100.0])
    >>> state.positions.shape, state.speeds.shape, state.bench_yaw.shape
    ((224, 2, 2), (224, 2), (223, 2))
    >>> state.speeds[0].tolist(), bool((state.segments == 0).all())
    ([1.0, 1.0], True)
    """

    times: np.ndarray
    s: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    speeds: np.ndarray
    segments: np.ndarray
    bench_yaw: np.ndarray


@dataclass(frozen=True, eq=False)
class Scenario:
    """
    A head moving at constant ``head_speed`` (m/s) along ``route``, at ``s_head0`` at t = 0.

    name: 'coil_in', 'turnaround' or 'path'; t_default (t0, t1) s: the window played and
    tabulated by default; pitch (m): the contest scenarios' spiral pitch (None on a path);
    turnaround: the ``TurnaroundCurve`` of a turnaround; rate_bounded: the motion is smooth on
    the contact search's step scale, so its rates bound a clearance between samples (the
    contest's motions, where the tests measure it); otherwise the search bounds by how far the
    handles travel, which needs only forward handles (``dragon_collision.contact_search``).

    The head travels s = s_head0 + head_speed t along the route:

    >>> scenario = coil_in(head_speed=2.0)
    >>> (scenario.head_s([0.0, 10.0]) - scenario.s_head0).tolist(), scenario.t_default
    ([0.0, 20.0], (0.0, 300.0))
    """

    name: str
    route: Route
    head_speed: float
    geometry: BenchGeometry
    t_default: Tuple[float, float]
    s_head0: float = 0.0
    pitch: Optional[float] = None
    turnaround: Optional[TurnaroundCurve] = None
    rate_bounded: bool = False

    @functools.cached_property
    def links(self) -> np.ndarray:
        """Return the link lengths (m, (H - 1,)) of the geometry, read-only."""
        links = self.geometry.link_lengths()
        links.setflags(write=False)
        return links

    def head_s(self, t) -> np.ndarray:
        """Return the head arc length s (m) at times t (s), any shape, held at the end."""
        t = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ValueError('times must be finite')
        return np.minimum(self.s_head0 + self.head_speed * t, self.route.s_max)

    def placement(self, times, n_links=None):
        """
        Return (ChainPlacement, signed speeds (H, T) m/s) at ``times`` (s, (T,)).

        Only the handles of the first ``n_links`` links (all by default). Speeds are exact
        (rigid links, along the tangents); 0 once the head is at the route's end.
        """
        times = np.asarray(times, dtype=float)
        links = self.links if n_links is None else self.links[:n_links]
        placed = place_chain(self.route, self.head_s(times), links)
        moving = np.where(self.s_head0 + self.head_speed * times <= self.route.s_max,
                          self.head_speed, 0.0)
        return placed, speeds_and_links(placed.positions, placed.tangents, moving)[0]

    def state(self, times) -> ChainState:
        """
        Chain state at ``times`` (s), scalar or (T,); a scalar gives T = 1.

        Raises ChainError when a handle cannot be placed.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if times.ndim != 1 or times.size < 1:
            raise ValueError('times must be a scalar or a non-empty 1-D array')
        placed, signed = self.placement(times)
        heading = placed.positions[:-1] - placed.positions[1:]
        rows = self.route.rows(placed.row)
        if isinstance(rows, int):       # every handle on one piece
            segments = np.full(placed.row.shape, min(max(rows - 1, 0), SEGMENT_SATURATION),
                               dtype=np.uint8)
        else:
            segments = np.clip(placed.row - 1, 0, SEGMENT_SATURATION).astype(np.uint8)
        return ChainState(
            times=times, s=placed.s, positions=placed.positions,
            velocities=signed[..., None] * placed.tangents, speeds=np.abs(signed),
            segments=segments, bench_yaw=np.arctan2(heading[..., 1], heading[..., 0]))


def coil_in_route(pitch: float) -> Route:
    """
    Return the coil-in spiral r = pitch / (2 pi) theta, inward from infinity to the centre.

    s = 0 at the centre, s = -L(theta) at theta (``spiral.arc_length``).

    >>> route = coil_in_route(0.55)
    >>> ring_16 = float(spiral.arc_length(32.0 * math.pi, 0.55 / (2.0 * math.pi)))
    >>> (route.position(-ring_16).round(9) + 0.0).tolist()
    [8.8, 0.0]
    """
    return Route.from_specs([SpiralSpec((0.0, 0.0), pitch, math.inf, 0.0)])


def turnaround_route(pitch: float, curve: TurnaroundCurve) -> Route:
    """
    Return the coil-in spiral to A, the turnaround's arcs, the coil-out spiral from B on.

    s = 0 at A, where the head enters the first arc; the coil-out is the coil-in spiral's
    point reflection (a negative pitch).

    >>> route = turnaround_route(1.7, turnaround_curve(1.7))
    >>> route.kinds.tolist(), bool(np.allclose(route.position(0.0), route.start))
    ([2, 1, 1, 2], True)
    """
    arcs = [ArcSpec(tuple(a.center), a.radius, a.start_angle, a.sweep_angle)
            for a in curve.arcs]
    return Route.from_specs([SpiralSpec((0.0, 0.0), pitch, math.inf, curve.entry_theta), *arcs,
                             SpiralSpec((0.0, 0.0), -pitch, curve.exit_theta, math.inf)])


def coil_in(pitch: float = contest.COIL_IN_PITCH_M, head_speed: float = contest.HEAD_SPEED_M_S,
            geometry: BenchGeometry = BenchGeometry(),
            theta0: float = contest.COIL_IN_THETA0_RAD) -> Scenario:
    """
    Coil-in along r = b * theta: head front handle at theta0 (rad) at t = 0, moving inward.

    t_default = (0, 300) s. At t = 0 the head front handle is on ring 16: theta0 = 32 pi,
    r = 16 x 0.55 m = 8.8 m.

    >>> coil_in().state(0.0).positions[0, 0].round(9) + 0.0
    array([8.8, 0. ])
    """
    pitch = PITCH.check(pitch)
    head_speed = HEAD_SPEED.check(head_speed)
    theta0 = START_ANGLE.check(theta0, 'theta0')
    geometry.validate()
    s0 = -float(spiral.arc_length(theta0, spiral.spiral_b(pitch)))
    return Scenario(name='coil_in', route=coil_in_route(pitch), head_speed=head_speed,
                    geometry=geometry, t_default=contest.COIL_IN_WINDOW_S, s_head0=s0,
                    pitch=pitch, rate_bounded=True)


def turnaround(pitch: float = contest.TURNAROUND_PITCH_M,
               head_speed: float = contest.HEAD_SPEED_M_S,
               geometry: BenchGeometry = BenchGeometry(),
               turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
               radius_ratio: float = contest.RADIUS_RATIO,
               shape: Optional[TurnaroundShape] = None) -> Scenario:
    """
    Coil-in spiral -> the turnaround's arcs -> coil-out spiral.

    ``shape`` (a ``TurnaroundShape``) defaults to two arcs entering at ``turnaround_radius``
    with R1 / R2 = ``radius_ratio`` (the contest's S-curve). t = 0 when the head front handle
    enters the first arc; t_default = (-100, 100) s.

    >>> state = turnaround().state(0.0)
    >>> round(float(np.hypot(*state.positions[0, 0])), 12), int(state.segments[0, 0])
    (4.5, 1)
    """
    pitch = PITCH.check(pitch)
    head_speed = HEAD_SPEED.check(head_speed)
    geometry.validate()
    if shape is None:
        shape = TurnaroundShape(turnaround_radius, (radius_ratio,))
    curve = turnaround_curve(pitch, shape)
    return Scenario(name='turnaround', route=turnaround_route(pitch, curve),
                    head_speed=head_speed, geometry=geometry,
                    t_default=contest.TURNAROUND_WINDOW_S, pitch=pitch, turnaround=curve,
                    rate_bounded=True)


def route_scenario(route, head_speed: float = contest.HEAD_SPEED_M_S,
                   geometry: BenchGeometry = BenchGeometry()) -> Scenario:
    """
    Return the head moving along a path of your own at ``head_speed`` (m/s) from t = 0.

    The head starts at the route's first point and stops at its last: t_default = (0,
    length / head_speed) s. Raises ValueError for a head speed out of its range, a bad
    geometry or a route without end.

    The contest's chain along a 500 m line: at t = 0 it lies straight behind the first point,
    the tail's rear handle 2.86 + 222 x 1.65 = 369.16 m back:

    >>> scenario = route_scenario(Route.from_points([(0.0, 0.0), (500.0, 0.0)]))
    >>> scenario.t_default, round(float(scenario.state(0.0).positions[-1, 0, 0]), 9)
    ((0.0, 500.0), -369.16)
    """
    if not isinstance(route, Route):
        raise ValueError(f'route must be a Route, got {type(route).__name__}')
    if not math.isfinite(route.length):
        raise ValueError('a path of your own has an end (a route with s_max = inf has none)')
    head_speed = HEAD_SPEED.check(head_speed)
    geometry.validate()
    return Scenario(name='path', route=route, head_speed=head_speed, geometry=geometry,
                    t_default=(0.0, route.length / head_speed))
