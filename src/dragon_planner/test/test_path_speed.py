"""
The largest head speed along a route, against dense finite differences of handle positions.

Reference (this file only): every handle is placed on a dense grid of head positions (2 mm, by
``place_on_route``, itself checked against a brute force in dragon_kinematics/test); its
speed ratio is the central difference |P_k(s + h) - P_k(s - h)| / 2h (h = 1e-7 m). The
module's answer must be at least every sampled ratio (it is the supremum) and within the
grid's resolution of the best of them.
"""

import math

from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.route import ArcSpec, LineSpec, Route
from dragon_kinematics.route_chain import place_on_route, RouteError
from dragon_kinematics.route_contest import turnaround_route
from dragon_kinematics.s_curve import s_curve
from dragon_planner.path_speed import max_head_speed_on_route
import numpy as np
import pytest


def finite_difference_max(route, links, spacing=2e-3, h=1e-7):
    """Return (largest sampled ratio, its handle, its head s) over the whole route."""
    heads = np.linspace(h, route.length - h, int(route.length / spacing) + 1)
    ahead = place_on_route(route, heads + h, links).positions
    behind = place_on_route(route, heads - h, links).positions
    ratio = np.hypot(*np.moveaxis(ahead - behind, -1, 0)) / (2.0 * h)
    k, j = np.unravel_index(np.argmax(ratio), ratio.shape)
    return float(ratio[k, j]), int(k), float(heads[j])


BEND = Route.from_pieces([ArcSpec((0.0, 3.0), 3.0, -math.pi / 2.0, math.pi / 2.0),
                          LineSpec((3.0, 3.0), (3.0, 23.0))])


def _corners(seed=3):
    rng = np.random.default_rng(seed)
    heading = np.cumsum(rng.uniform(-0.7, 0.7, 12))
    steps = rng.uniform(2.0, 5.0, 12)[:, None] * np.stack([np.cos(heading), np.sin(heading)],
                                                          axis=-1)
    return Route.from_points(np.concatenate([[[0.0, 0.0]], np.cumsum(steps, axis=0)]))


@pytest.mark.parametrize('route, rtol', [(BEND, 1e-6), (_corners(), 5e-3)],
                         ids=['arc then line (smooth maximum)', 'polyline (a jump at a corner)'])
def test_the_maximum_is_the_finite_differences(route, rtol):
    geometry = BenchGeometry(n_benches=6)
    result = max_head_speed_on_route(route, 2.0, geometry)
    value, handle, head_s = finite_difference_max(route, geometry.link_lengths())
    assert result.max_speed_ratio >= value * (1.0 - 1e-6)
    assert result.max_speed_ratio <= value * (1.0 + rtol)
    assert result.head_speed == pytest.approx(2.0 / result.max_speed_ratio, rel=1e-15)
    if rtol < 1e-5:         # a smooth maximum: the same place and handle
        assert result.head_s == pytest.approx(head_s, abs=5e-3)
        assert handle in result.tied_handles
    # the answer is met there: one-sided differences on the side of the supremum
    links = geometry.link_lengths()
    at = np.array([result.head_s - 2e-7, result.head_s, result.head_s + 2e-7])
    p = place_on_route(route, np.clip(at, 0.0, route.length), links).positions
    sides = np.hypot(*np.moveaxis(np.diff(p, axis=1), -1, 0)) / 2e-7
    assert sides.max() == pytest.approx(result.max_speed_ratio, rel=1e-5)


def test_along_a_line_the_head_may_go_at_the_limit():
    result = max_head_speed_on_route(Route.from_points([(0, 0), (30, 10)]), 1.5,
                                     BenchGeometry(n_benches=8))
    assert result.head_speed == pytest.approx(1.5, rel=1e-14)
    assert result.tied_handles == tuple(range(9))


def test_the_contest_turnaround_as_a_route_gives_problem_5():
    """
    Spiral, the S-curve's arcs, the coil-out, over the contest's window at its answer.

    At 1.246266 m/s the window t in [-100, 100] s is s in [-124.63, 124.63] m about the arc
    entry; the maximum lies inside, so the route's answer is the contest's.
    """
    reach = 100.0 * 1.246266
    route, _ = turnaround_route(behind=reach, after=reach - s_curve(1.7).total_length)
    result = max_head_speed_on_route(route, contest.SPEED_LIMIT_M_S, BenchGeometry())
    assert round(result.head_speed, 6) == 1.246266
    assert result.handle_index == 3


def test_a_route_the_chain_cannot_follow_has_no_head_speed():
    a = math.radians(150.0)
    hairpin = Route.from_points([(0, 0), (10, 0), (10 + 8 * math.cos(a), 8 * math.sin(a))])
    with pytest.raises(RouteError, match='at t = 12.86 s handle 1: its point at the spacing'):
        max_head_speed_on_route(hairpin, 2.0, BenchGeometry(n_benches=5))
