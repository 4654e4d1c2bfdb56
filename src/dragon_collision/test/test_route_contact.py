"""
First contact on routes of your own, against shapely polygons on a fine time grid, bisected.

Reference (this file only): the benches at each time are shapely polygons built from the
placed handles (the placement itself is checked against a brute force in
dragon_kinematics/test/test_route.py); GEOS alone decides whether two non-adjacent benches
intersect, on a grid of 0.02 s, and each pair touching at the first touching grid time is
bisected on its own to 1e-9 s. Nothing of the project's collision code is used.
"""

import math

from dragon_collision._moving_benches import sample_frames
from dragon_collision._search_grid import COARSE_TRAVEL
from dragon_collision._step_bound import pair_values, route_lower_bound
from dragon_collision.contact_search import earliest_contact
from dragon_collision.route_contact import first_contact_on_route
from dragon_collision.sat import signed_clearance
from dragon_kinematics import spiral
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError
from dragon_kinematics.route import ArcSpec, LineSpec, Route, SpiralSpec
from dragon_kinematics.scenarios import route_scenario
import numpy as np
import pytest
from shapely import STRtree
from shapely.geometry import Polygon

GEOMETRY = BenchGeometry(n_benches=30)


def polygons(positions, geometry):
    """One rectangle per bench: its length along the handles' line, hole_offset beyond each."""
    out = []
    for k in range(positions.shape[0] - 1):
        front, rear = positions[k], positions[k + 1]
        axis = (front - rear) / np.linalg.norm(front - rear)
        normal = np.array([-axis[1], axis[0]]) * geometry.width / 2.0
        a, b = rear - geometry.hole_offset * axis, front + geometry.hole_offset * axis
        out.append(Polygon([a - normal, b - normal, b + normal, a + normal]))
    return out


def touching(scenario, t):
    polys = polygons(scenario.state(t).positions[:, 0], scenario.geometry)
    first, second = STRtree(polys).query(polys, predicate='intersects')
    keep = second >= first + 2
    return sorted(zip(first[keep].tolist(), second[keep].tolist()))


def shapely_first_contact(scenario, dt=0.02):
    """Return [(time, a, b)] of the pairs touching first, earliest first, or []."""
    t_end = scenario.t_default[1]
    grid = np.append(np.arange(0.0, t_end, dt), t_end)
    for lo, hi in zip(grid[:-1], grid[1:]):
        pairs = touching(scenario, hi)
        if not pairs:
            continue
        found = []
        for a, b in pairs:
            inside, outside = hi, lo
            while inside - outside > 1e-9:
                mid = 0.5 * (inside + outside)
                if (a, b) in touching(scenario, mid):
                    inside = mid
                else:
                    outside = mid
            found.append((inside, a, b))
        return sorted(found)
    return []


def loop(radius=4.3):
    """Along +x, round a circle and straight down across the chain's own body."""
    return Route.from_pieces([
        LineSpec((0.0, 0.0), (10.0, 0.0)),
        ArcSpec((10.0, radius), radius, -math.pi / 2.0, 1.5 * math.pi),
        LineSpec((10.0 - radius, radius), (10.0 - radius, -10.0))])


def polyline_loop():
    """Return a parade loop as a polyline of 5 cm steps, the head coming round to its tail."""
    t = np.linspace(0.0, 1.0, 1001)
    angle = 2.0 * math.pi * 1.1 * t
    radius = 7.0 + 1.5 * t
    xy = np.stack([radius * np.sin(angle), 7.0 - radius * np.cos(angle)], axis=-1)
    return Route.from_points(xy)


def square():
    """Go round a 12 m square and down across the tail (right angles: the certificate's limit)."""
    return Route.from_points([(0, 0), (12, 0), (12, 12), (0, 12), (0, -5)])


ROUTES = [loop(), polyline_loop(), square()]
IDS = ['pieces', 'polyline', 'square']


@pytest.mark.parametrize('route', ROUTES, ids=IDS)
def test_first_contact_on_a_looping_route_is_shapelys(route):
    scenario = route_scenario(route, 0.8, GEOMETRY)
    event = first_contact_on_route(scenario)
    expected = shapely_first_contact(scenario)
    assert expected, 'the reference sees no contact'
    time = expected[0][0]
    # pairs touching first together (the head meeting two benches where they overlap at
    # their shared handle), else the one pair
    first = [(a, b) for t, a, b in expected if t - time < 1e-7]
    assert event.time == pytest.approx(time, abs=1e-3)
    assert abs(event.time - time) < 1e-6
    assert (event.bench_a, event.bench_b) in first, (event, expected)
    assert len(first) == 1 or route.pieces > 3


def test_the_repeat_reduction_gives_the_all_pairs_answer():
    scenario = route_scenario(polyline_loop(), 1.0, GEOMETRY)
    fast = first_contact_on_route(scenario)
    slow = first_contact_on_route(scenario, use_repeats=False, check=False)
    assert fast.time == pytest.approx(slow.time, abs=1e-9)
    # the head meets two benches at their shared handle at once (shapely: both touch just
    # after): either may be named, by either search
    tied = touching(scenario, fast.time + 1e-7)
    assert (fast.bench_a, fast.bench_b) in tied and (slow.bench_a, slow.bench_b) in tied


def test_no_contact_on_an_open_route():
    bend = Route.from_pieces([LineSpec((0.0, 0.0), (20.0, 0.0)),
                              ArcSpec((20.0, 10.0), 10.0, -math.pi / 2.0, math.pi)])
    scenario = route_scenario(bend, 1.0, GEOMETRY)
    assert first_contact_on_route(scenario) is None
    assert shapely_first_contact(scenario, dt=0.1) == []


def test_a_route_the_chain_cannot_follow_is_refused():
    a = math.radians(160.0)
    hairpin = Route.from_points([(0, 0), (30, 0), (30 + 20 * math.cos(a), 20 * math.sin(a))])
    with pytest.raises(ChainError, match=r'at t = 32.86 s handle 1: its point at the spacing'):
        first_contact_on_route(route_scenario(hairpin, 1.0, GEOMETRY))


def test_a_route_whose_handles_may_move_backwards_is_not_searched():
    r = 1.0
    u_turn = Route.from_pieces([LineSpec((-10, 0), (0, 0)),
                                ArcSpec((0, r), r, -math.pi / 2, math.pi),
                                LineSpec((0, 2 * r), (-10, 2 * r))])
    scenario = route_scenario(u_turn, 1.0, BenchGeometry(head_length=2.2, n_benches=8))
    with pytest.raises(ChainError, match=r'at t = 11.5708 s handle 1: .* more than a right'):
        first_contact_on_route(scenario)


@pytest.mark.parametrize('route', ROUTES, ids=IDS)
def test_the_travel_bound_holds_between_samples(route):
    """
    The route bound's premise and its result, on a grid 50 times finer than the coarse steps.

    Every bench corner stays within g x its handles' travel of where it was at the step's
    start (g the travel gain), and the exact clearance of every non-adjacent pair stays above
    the step's lower bound, corners and joints crossed in between included.
    """
    scenario = route_scenario(route, 1.0, GEOMETRY)
    coarse = np.arange(0.0, scenario.t_default[1], COARSE_TRAVEL)
    n = coarse.size - 1
    fine = np.linspace(0.0, coarse[-1], 50 * n + 1)
    cf, ff = sample_frames(scenario, coarse), sample_frames(scenario, fine)
    start = np.repeat(np.arange(n), 50)                     # the step of each fine time
    corners = ff.rects.corners()[:-1]
    moved = np.hypot(*np.moveaxis(corners - cf.rects.corners()[start], -1, 0)).max(axis=-1)
    travel = np.abs(ff.handle_s[:-1] - cf.handle_s[start])
    allowed = cf.travel_gain * (travel[:, :-1] + travel[:, 1:])
    assert (moved <= allowed + 1e-12).all()
    first, second = np.triu_indices(GEOMETRY.n_benches, k=2)
    frame = np.repeat(np.arange(n), first.size)
    a, b = np.tile(first, n), np.tile(second, n)
    low = route_lower_bound(pair_values(cf, frame, a, b), pair_values(cf, frame + 1, a, b))
    exact = signed_clearance(ff.rects.take((slice(None), first)),
                             ff.rects.take((slice(None), second)))[:-1]
    seen = exact.reshape(n, 50, first.size).min(axis=1).ravel()
    assert (seen >= low - 1e-12).all()
    assert (low > 0.0).mean() > 0.5          # and it clears most pair-steps at once


def test_earliest_contact_takes_a_route_window_of_its_own():
    """The generic search takes any window of a route scenario (here the last 10 s)."""
    scenario = route_scenario(loop(), 1.0, GEOMETRY)
    event = first_contact_on_route(scenario)
    later = earliest_contact(scenario, event.time - 10.0, scenario.t_default[1])
    assert later.time == pytest.approx(event.time, abs=1e-9)


def test_the_contest_coil_in_limit_on_its_route():
    """
    The coil-in as a path of your own: 412.473838 s after the contest's start, benches 0, 8.

    A route a client sends is searched with the bound by the handles' travel (it is not
    ``rate_bounded``), the contest's coil-in with the rates' bound: the same contact.
    """
    route = Route.from_pieces([SpiralSpec((0.0, 0.0), 0.55, 200.0, 0.0)])
    b = 0.55 / (2.0 * math.pi)
    s0 = float(spiral.arc_length(200.0, b) - spiral.arc_length(32.0 * math.pi, b))
    scenario = route_scenario(route, 1.0)
    assert not scenario.rate_bounded
    event = earliest_contact(scenario, s0 + 400.0, s0 + 420.0)
    assert (round(event.time - s0, 6), event.bench_a, event.bench_b) == (412.473838, 0, 8)
