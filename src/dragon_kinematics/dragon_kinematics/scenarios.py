"""
The contest scenarios: coil-in along the spiral and the S-curve turnaround, sampled in time.

A ``Scenario`` ties a path, the head speed and the bench geometry together; ``state(times)``
places the whole chain at each time and returns positions, velocities, speeds, segments and
bench yaws as a ``ChainState``. Units: s (time), m, m/s, rad.
"""

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from . import contest
from .bench import BenchGeometry
from .chain import place_chain
from .inputs import HEAD_SPEED, PITCH, START_ANGLE
from .paths import coil_in_path, PiecewisePath, turnaround_path
from .s_curve import s_curve, SCurve
from .velocities import speeds_and_links


@dataclass(frozen=True, eq=False)
class ChainState:
    """
    The chain at T times; H = n_handles, B = n_benches = H - 1.

    times (T,) s; s (H, T) path arc length of each handle (m); positions (H, T, 2) m;
    velocities (H, T, 2) m/s; speeds (H, T) m/s, >= 0; segments (H, T) uint8 (SEGMENT_*);
    bench_yaw (B, T) rad in [-pi, pi]: yaw of bench k = polar angle of the direction from its
    rear handle k+1 to its front handle k (the bench's heading, towards the head).

    The contest's 224 handles (223 benches) at two times of the coil-in:

    >>> from dragon_kinematics.paths import SEGMENT_COIL_IN
    >>> state = coil_in().state([0.0, 100.0])
    >>> state.positions.shape, state.speeds.shape, state.bench_yaw.shape
    ((224, 2, 2), (224, 2), (223, 2))
    >>> state.speeds[0].tolist(), bool((state.segments == SEGMENT_COIL_IN).all())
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
    A head moving at constant ``head_speed`` (m/s) along ``path``, at ``s_head0`` at t = 0.

    name: 'coil_in' or 'turnaround'; t_default (t0, t1) s: the contest time window;
    turnaround: the SCurve of a turnaround scenario (None for coil-in).

    The head travels s = s_head0 + head_speed t along the path:

    >>> scenario = coil_in(head_speed=2.0)
    >>> scenario.head_s([0.0, 10.0]).tolist(), scenario.t_default
    ([0.0, 20.0], (0.0, 300.0))
    """

    name: str
    path: PiecewisePath
    head_speed: float
    geometry: BenchGeometry
    pitch: float
    s_head0: float
    t_default: Tuple[float, float]
    turnaround: Optional[SCurve] = None

    def head_s(self, t) -> np.ndarray:
        """Return the head arc length s (m) at times t (s), any shape."""
        t = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ValueError('times must be finite')
        return self.s_head0 + self.head_speed * t

    def state(self, times) -> ChainState:
        """
        Chain state at ``times`` (s), scalar or (T,); a scalar gives T = 1.

        Raises ChainError when a time cannot be placed (head past the spiral centre...).
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if times.ndim != 1 or times.size < 1:
            raise ValueError('times must be a scalar or a non-empty 1-D array')
        s_head = self.head_s(times)
        placement = place_chain(self.path, s_head, self.geometry.link_lengths())
        positions = placement.positions
        signed, heading = speeds_and_links(positions, placement.tangents, self.head_speed)
        velocities = signed[..., None] * placement.tangents
        return ChainState(
            times=times, s=placement.s, positions=positions, velocities=velocities,
            speeds=np.abs(signed), segments=self.path.kinds[placement.index],
            bench_yaw=np.arctan2(heading[..., 1], heading[..., 0]))


def coil_in(pitch: float = contest.COIL_IN_PITCH_M, head_speed: float = contest.HEAD_SPEED_M_S,
            geometry: BenchGeometry = BenchGeometry(),
            theta0: float = contest.COIL_IN_THETA0_RAD) -> Scenario:
    """
    Coil-in along r = b * theta: head front handle at theta0 (rad) at t = 0, moving inward.

    Path s = L(theta0) - L(theta) (s_head0 = 0); t_default = (0, 300) s.

    At t = 0 the head front handle is on ring 16: theta0 = 32 pi, r = 16 x 0.55 m = 8.8 m.

    >>> scenario = coil_in()
    >>> scenario.state(0.0).positions[0, 0].round(9) + 0.0
    array([8.8, 0. ])
    """
    pitch = PITCH.check(pitch)
    head_speed = HEAD_SPEED.check(head_speed)
    theta0 = START_ANGLE.check(theta0, 'theta0')
    geometry.validate()
    return Scenario(name='coil_in', path=coil_in_path(pitch, theta0), head_speed=head_speed,
                    geometry=geometry, pitch=pitch, s_head0=0.0,
                    t_default=contest.COIL_IN_WINDOW_S, turnaround=None)


def turnaround(pitch: float = contest.TURNAROUND_PITCH_M,
               head_speed: float = contest.HEAD_SPEED_M_S,
               geometry: BenchGeometry = BenchGeometry(),
               turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
               radius_ratio: float = contest.RADIUS_RATIO) -> Scenario:
    """
    Coil-in spiral -> arc1 -> arc2 -> coil-out spiral of ``s_curve``.

    t = 0 when the head front handle enters arc1 (s = 0 there, s_head0 = 0);
    t_default = (-100, 100) s.

    At t = 0 the head front handle is on the turnaround circle, r = 4.5 m, entering arc 1:

    >>> state = turnaround().state(0.0)
    >>> round(float(np.hypot(*state.positions[0, 0])), 12), int(state.segments[0, 0])
    (4.5, 1)
    """
    pitch = PITCH.check(pitch)
    head_speed = HEAD_SPEED.check(head_speed)
    geometry.validate()
    curve = s_curve(pitch, turnaround_radius, radius_ratio)
    return Scenario(name='turnaround', path=turnaround_path(pitch, curve),
                    head_speed=head_speed, geometry=geometry, pitch=pitch, s_head0=0.0,
                    t_default=contest.TURNAROUND_WINDOW_S, turnaround=curve)


def route_scenario(route, head_speed: float = contest.HEAD_SPEED_M_S,
                   geometry: BenchGeometry = BenchGeometry()):
    """
    Return the head moving along a ``route.Route`` at ``head_speed`` (m/s) from t = 0.

    Returns a ``route_motion.RouteScenario``: the same ``state(times)`` as the contest's
    scenarios (``segments``: the route piece of each handle, saturated at 255), ``head_speed``,
    ``geometry``, ``t_default`` = (0, length / head_speed) s. Raises ValueError for a head
    speed out of its range or a bad geometry.

    The contest's chain along a 500 m line: at t = 0 it lies straight behind the first point,
    the tail's rear handle 2.86 + 222 x 1.65 = 369.16 m back:

    >>> from dragon_kinematics.route import Route
    >>> scenario = route_scenario(Route.from_points([(0.0, 0.0), (500.0, 0.0)]))
    >>> scenario.t_default, round(float(scenario.state(0.0).positions[-1, 0, 0]), 9)
    ((0.0, 500.0), -369.16)
    """
    from .route_motion import make_route_scenario
    return make_route_scenario(route, head_speed, geometry)
