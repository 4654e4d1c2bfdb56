"""
A head moving along a route at constant speed, and the contest's routes built in one place.

Units: s, m, m/s, rad. Design notes: docs/kinematics.md#scenarios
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

__all__ = ['coil_in', 'route_scenario', 'turnaround']

#: The largest piece index a ChainState's uint8 ``segments`` can hold (higher ones read 255).
SEGMENT_SATURATION = 255


@dataclass(frozen=True, eq=False)
class ChainState:
    """
    The chain at T times; H = n_handles, B = H - 1 benches.

    times (T,) s; s (H, T) m; positions (H, T, 2) m; velocities (H, T, 2) m/s; speeds (H, T) m/s
    >= 0; segments (H, T) uint8: the piece each handle is on (turnaround: 0 coil-in, 1 .. n the
    arcs, n + 1 coil-out); bench_yaw (B, T) rad: polar angle of rear handle k+1 -> front handle k.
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

    name: 'coil_in', 'turnaround' or 'path'; t_default (t0, t1) s: the window played by default;
    pitch (m; None on a path); turnaround: its ``TurnaroundCurve``; rate_bounded: docs.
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
        """Return (ChainPlacement, signed speeds (H, T) m/s) of the first ``n_links`` links."""
        times = np.asarray(times, dtype=float)
        links = self.links if n_links is None else self.links[:n_links]
        placed = place_chain(self.route, self.head_s(times), links)
        moving = np.where(self.s_head0 + self.head_speed * times <= self.route.s_max,
                          self.head_speed, 0.0)
        return placed, speeds_and_links(placed.positions, placed.tangents, moving)[0]

    def state(self, times) -> ChainState:
        """Return the ``ChainState`` at ``times`` (s, scalar or (T,)); ChainError: unplaceable."""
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
    """Return the coil-in spiral from infinity inward to the centre (s = 0 there)."""
    return Route.from_specs([SpiralSpec((0.0, 0.0), pitch, math.inf, 0.0)])


def turnaround_route(pitch: float, curve: TurnaroundCurve) -> Route:
    """Return the coil-in spiral to A, the arcs, the coil-out (reflected) spiral: s = 0 at A."""
    arcs = [ArcSpec(tuple(a.center), a.radius, a.start_angle, a.sweep_angle)
            for a in curve.arcs]
    return Route.from_specs([SpiralSpec((0.0, 0.0), pitch, math.inf, curve.entry_theta), *arcs,
                             SpiralSpec((0.0, 0.0), -pitch, curve.exit_theta, math.inf)])


def coil_in(pitch: float = contest.COIL_IN_PITCH_M, head_speed: float = contest.HEAD_SPEED_M_S,
            geometry: BenchGeometry = BenchGeometry(),
            theta0: float = contest.COIL_IN_THETA0_RAD) -> Scenario:
    """
    Coil-in along r = b theta, b = pitch / (2 pi): the head moving inward from theta0 at t = 0.

    >>> coil_in().state(0.0).positions[0, 0].round(9) + 0.0    # ring 16: r = 16 x 0.55 m
    array([8.8, 0. ])

    Parameters
    ----------
    pitch, head_speed : float
        Spiral pitch (m); speed (m/s) of the head front handle.
    geometry : BenchGeometry
        The benches.
    theta0 : float
        Polar angle (rad) of the head front handle at t = 0.

    Returns
    -------
    Scenario
        t_default = (0, 300) s.

    Raises
    ------
    ValueError
        A value out of its range (``inputs``) or a bad geometry.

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
    Coil-in spiral -> the turnaround's arcs -> coil-out spiral; t = 0 entering the first arc.

    Parameters
    ----------
    pitch, head_speed, geometry
        As ``coil_in``'s.
    turnaround_radius, radius_ratio : float
        Radius (m) where the arcs start and R1 / R2 of the S-curve, unless ``shape`` is given.
    shape : TurnaroundShape, optional
        The arcs.

    Returns
    -------
    Scenario
        t_default = (-100, 100) s.

    Raises
    ------
    ValueError
        A value out of its range, a bad geometry, or arcs that do not fit.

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
    Return the head moving along a path of your own from its first point at t = 0.

    Parameters
    ----------
    route : Route
        The path; the head stops at its end.
    head_speed, geometry
        As ``coil_in``'s.

    Returns
    -------
    Scenario
        t_default = (0, length / head_speed) s.

    Raises
    ------
    ValueError
        Not a Route or one without end, a head speed out of its range, a bad geometry.

    """
    if not isinstance(route, Route):
        raise ValueError(f'route must be a Route, got {type(route).__name__}')
    if not math.isfinite(route.length):
        raise ValueError('a path of your own has an end (a route with s_max = inf has none)')
    head_speed = HEAD_SPEED.check(head_speed)
    geometry.validate()
    return Scenario(name='path', route=route, head_speed=head_speed, geometry=geometry,
                    t_default=(0.0, route.length / head_speed))
