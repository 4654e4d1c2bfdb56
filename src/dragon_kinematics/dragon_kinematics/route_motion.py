"""
A head moving along a route at constant speed, as a scenario: the chain at any time.

The head's front handle starts at the route's first point at t = 0 and moves along it at
``head_speed`` (m/s of arc length); before t = 0 it is on the straight extension behind the
first point (the chain lined up behind the head), after ``t_default[1]`` = length / head_speed
it has stopped at the last point (every speed 0 from then on). ``state(times)`` returns the
same ``ChainState`` as the contest's scenarios, with ``segments`` the index of the route piece
each handle is on, saturated at 255 (ChainState.segments and DragonState.segments are uint8);
``placement`` gives the piece indices in full. Units: s, m, m/s, rad.
"""

from dataclasses import dataclass

import numpy as np

from .bench import BenchGeometry
from .inputs import HEAD_SPEED
from .route import Route
from .route_chain import handle_ratios, place_on_route
from .scenarios import ChainState

__all__ = ['RouteScenario', 'SEGMENT_SATURATION']

#: The largest piece index a ChainState's uint8 ``segments`` can hold (higher ones read 255).
SEGMENT_SATURATION = 255


@dataclass(frozen=True, eq=False)
class RouteScenario:
    """
    The dragon's head moving along ``route`` at ``head_speed`` (m/s) from t = 0.

    ``path`` is the route (the name the contact search reads); ``t_default`` = (0, length /
    head_speed) s: from the first point to the last. Build it with
    ``scenarios.route_scenario``.

    Three benches along a 10 m line: at t = 2 s the head is 2 m along, each handle one link
    behind the one in front:

    >>> from dragon_kinematics.scenarios import route_scenario
    >>> from dragon_kinematics.route import Route
    >>> line = Route.from_points([(0.0, 0.0), (10.0, 0.0)])
    >>> geometry = BenchGeometry(n_benches=3)
    >>> scenario = route_scenario(line, 1.0, geometry)
    >>> scenario.t_default, scenario.state(2.0).positions[:, 0, 0].round(12).tolist()
    ((0.0, 10.0), [2.0, -0.86, -2.51, -4.16])
    >>> scenario.state(11.0).speeds[:, 0].tolist()          # stopped at the end
    [0.0, 0.0, 0.0, 0.0]
    """

    route: Route
    head_speed: float
    geometry: BenchGeometry
    name: str = 'route'
    s_head0: float = 0.0
    turnaround: object = None
    pitch: object = None

    @property
    def path(self) -> Route:
        """Return the route (the contact search's name for a scenario's path)."""
        return self.route

    @property
    def t_default(self):
        """Return (0, length / head_speed) s: the head from the first point to the last."""
        return (0.0, self.route.length / self.head_speed)

    def head_s(self, t) -> np.ndarray:
        """Return the head arc length s (m) at times t (s): v t, held at the end once there."""
        t = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ValueError('times must be finite')
        return np.minimum(self.head_speed * t, self.route.length)

    def placement(self, times, n_links=None):
        """
        Return (RoutePlacement, tangents (H, T, 2), signed speeds (H, T) m/s) at ``times``.

        Only the handles of the first ``n_links`` links (all by default). Speeds are exact
        (rigid links, along the tangents); 0 at times after the head reached the end.
        """
        times = np.asarray(times, dtype=float)
        links = self.geometry.link_lengths()
        if n_links is not None:
            links = links[:n_links]
        placed = place_on_route(self.route, self.head_s(times), links)
        moving = np.where(times <= self.t_default[1], self.head_speed, 0.0)
        tangents = self.route.tangent(placed.s)
        return placed, tangents, handle_ratios(self.route, placed, tangents) * moving

    def state(self, times) -> ChainState:
        """
        Chain state at ``times`` (s), scalar or (T,); a scalar gives T = 1.

        Raises RouteError (a ChainError) when a handle cannot be placed.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if times.ndim != 1 or times.size < 1:
            raise ValueError('times must be a scalar or a non-empty 1-D array')
        placed, tangents, signed = self.placement(times)
        heading = placed.positions[:-1] - placed.positions[1:]
        segments = np.minimum(placed.piece, SEGMENT_SATURATION).astype(np.uint8)
        return ChainState(
            times=times, s=placed.s, positions=placed.positions,
            velocities=signed[..., None] * tangents, speeds=np.abs(signed),
            segments=segments, bench_yaw=np.arctan2(heading[..., 1], heading[..., 0]))


def make_route_scenario(route, head_speed, geometry=BenchGeometry()):
    """Check the arguments and return the RouteScenario (``scenarios.route_scenario``)."""
    if not isinstance(route, Route):
        raise ValueError(f'route must be a Route, got {type(route).__name__}')
    head_speed = HEAD_SPEED.check(head_speed)
    geometry.validate()
    return RouteScenario(route=route, head_speed=head_speed, geometry=geometry)
