"""
Routes of your own: the path's evaluation, the chain placed on it, bad paths refused.

Reference placement (this file only): the path is evaluated by code of its own (a polyline by
np.interp on the cumulative lengths, arcs from centre, radius and angles, the straight
extension before s = 0), and handle k + 1 is found by a dense scan backwards from handle k
(2 mm steps) for the FIRST sign change of |X(s) - X_k| - d (brute force: this is what "the first
point met walking back" means), refined by bisection to round-off. Nothing of the module's
walk, Newton or certificates is used.
"""

import math
from types import SimpleNamespace

from dragon_kinematics import spiral, walk
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError, place_chain
from dragon_kinematics.followability import check_followable
from dragon_kinematics.route import ArcSpec, LineSpec, Route, SpiralSpec
from dragon_kinematics.scenarios import coil_in, route_scenario, turnaround, turnaround_route
from dragon_kinematics.turnaround_shape import turnaround_curve, TurnaroundShape
import numpy as np
import pytest

TOL_POS = 1e-9
LINKS = np.r_[2.86, np.full(9, 1.65)]


def polyline_eval(xy):
    """Return X(s) of the polyline through xy (N, 2), straight back before s = 0."""
    seg = np.hypot(*np.diff(xy, axis=0).T)
    cum = np.concatenate(([0.0], np.cumsum(seg)))
    d0 = (xy[1] - xy[0]) / seg[0]

    def position(s):
        s = np.asarray(s, dtype=float)
        out = np.stack([np.interp(s, cum, xy[:, 0]), np.interp(s, cum, xy[:, 1])], axis=-1)
        neg = s < 0.0
        out[neg] = xy[0] + s[neg][:, None] * d0
        return out
    return position


def pieces_eval(segs):
    """Return X(s) of [('L', s0, (p, t)) or ('A', s0, (c, R, a0, sign))], straight before 0."""
    starts = np.array([seg[1] for seg in segs])

    def one(kind, par, u):
        if kind == 'L':
            return par[0] + u[:, None] * par[1]
        c, r, a0, sign = par
        a = a0 + sign * u / r
        return c + r * np.stack([np.cos(a), np.sin(a)], axis=-1)

    kind0, _, par0 = segs[0]
    p0 = one(kind0, par0, np.zeros(1))[0]
    if kind0 == 'L':
        t0 = par0[1]
    else:
        t0 = par0[3] * np.array([-math.sin(par0[2]), math.cos(par0[2])])

    def position(s):
        s = np.asarray(s, dtype=float)
        out = np.empty(s.shape + (2,))
        i = np.clip(np.searchsorted(starts, s, 'right') - 1, 0, len(segs) - 1)
        for j in np.unique(i):
            m = i == j
            out[m] = one(segs[j][0], segs[j][2], s[m] - segs[j][1])
        neg = s < 0.0
        out[neg] = p0 + s[neg][:, None] * t0
        return out
    return position


def first_behind(position, s_front, d, special=None, step=2e-3):
    """
    Brute force: the first s behind s_front with |X(s) - X(s_front)| = d.

    ``special(a)``: arc lengths that must be among the samples (the vertices of a polyline,
    the points of an arc farthest from a): where the distance exceeds d on a segment it does
    at an end (it is convex), on an arc at an end or its farthest point, so no brief
    excursion beyond d hides between samples.
    """
    a = position(np.array([s_front]))[0]
    top = s_front - d
    while True:
        ss = top - step * np.arange(4000)
        if special is not None:
            extra = special(a)
            extra = extra[(extra < top) & (extra > ss[-1])]
            ss = np.sort(np.concatenate([ss, extra]))[::-1]
        c = np.hypot(*(position(ss) - a).T) - d
        hit = np.flatnonzero(c >= 0.0)
        if hit.size:
            i = hit[0]
            if i == 0:
                return ss[0]
            inside, outside = ss[i - 1], ss[i]
            while True:
                mid = 0.5 * (inside + outside)
                if mid in (inside, outside):
                    return mid
                if np.hypot(*(position(np.array([mid]))[0] - a)) < d:
                    inside = mid
                else:
                    outside = mid
        top = ss[-1] - step


def reference_chain(position, s_head, links, special=None):
    s = [s_head]
    for d in links:
        s.append(first_behind(position, s[-1], d, special))
    return np.array(s)


def polyline_special(xy):
    """Return the vertices' arc lengths (the ``special`` of ``first_behind``)."""
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
    return lambda a: cum


def pieces_special(segs):
    """Return the piece ends and every arc's point farthest from a (``first_behind``)."""
    starts = np.array([seg[1] for seg in segs])
    arcs = [(s0, par) for kind, s0, par in segs if kind == 'A']
    ends = np.append(starts[1:], np.inf)
    lengths = {s0: end - s0 for s0, end in zip(starts, ends)}

    def special(a):
        out = [starts]
        for s0, (c, r, a0, sign) in arcs:
            far = math.atan2(c[1] - a[1], c[0] - a[0])
            u = ((sign * (far - a0)) % (2.0 * math.pi)) * r
            out.append(np.array([s0 + u for u in (u, u + 2.0 * math.pi * r)
                                 if u <= lengths[s0]]))
        return np.concatenate(out)
    return special


def random_polyline(rng, n=40, max_turn=2.9):
    turn = rng.uniform(-max_turn, max_turn, n)
    angle = np.cumsum(turn)
    seg = rng.uniform(0.2, 3.0, n)
    steps = np.stack([seg * np.cos(angle), seg * np.sin(angle)], axis=-1)
    return np.concatenate([[[0.0, 0.0]], np.cumsum(steps, axis=0)])


def random_pieces(rng, n=12):
    """Random lines and arcs, joined end to end, 40 % of the joints a corner."""
    p, heading, s0 = np.zeros(2), 0.0, 0.0
    specs, segs = [], []
    for _ in range(n):
        if rng.random() < 0.4:
            heading += rng.uniform(-2.5, 2.5)
        t = np.array([math.cos(heading), math.sin(heading)])
        if rng.random() < 0.5:
            length = rng.uniform(0.3, 4.0)
            specs.append(LineSpec(tuple(p), tuple(p + length * t)))
            segs.append(('L', s0, (p.copy(), t)))
            p = p + length * t
        else:
            r, sign = rng.uniform(0.4, 5.0), rng.choice([-1.0, 1.0])
            sweep = sign * rng.uniform(0.2, 2.0 * math.pi)
            c = p + r * sign * np.array([-t[1], t[0]])
            a0 = math.atan2(p[1] - c[1], p[0] - c[0])
            specs.append(ArcSpec(tuple(c), r, a0, sweep))
            segs.append(('A', s0, (c, r, a0, sign)))
            length = r * abs(sweep)
            p = c + r * np.array([math.cos(a0 + sweep), math.sin(a0 + sweep)])
            heading += sweep
        s0 += length
    return specs, segs, s0


@pytest.mark.parametrize('seed', range(6))
def test_handles_on_random_polylines_with_sharp_corners(seed):
    rng = np.random.default_rng(seed)
    xy = random_polyline(rng)
    route = Route.from_points(xy)
    heads = np.concatenate(([0.0, route.length], rng.uniform(0.0, route.length, 4)))
    placed = place_chain(route, heads, LINKS)
    position = polyline_eval(xy)
    for j, s_head in enumerate(heads):
        expected = position(reference_chain(position, s_head, LINKS, polyline_special(xy)))
        assert np.abs(placed.positions[:, j] - expected).max() < TOL_POS
    chords = np.hypot(*np.moveaxis(np.diff(placed.positions, axis=0), -1, 0))
    assert np.allclose(chords, LINKS[:, None], rtol=0, atol=1e-12)


def test_a_brief_excursion_beyond_the_spacing_is_the_first_point():
    """
    A corner pokes out of the spacing circle by 0.7 mm, 3.6 m before a 2 mm scan's first root.

    With the head at 61.892 m the chord to the path behind first reaches 2.86 m near the
    corner at s = 57.59 and is back below it a few millimetres on; a scan of the path in 2 mm
    steps that skips the vertices misses that and finds s = 53.99.
    """
    xy = random_polyline(np.random.default_rng(1008))
    route, position = Route.from_points(xy), polyline_eval(xy)
    s_head = 61.89224481631025
    s = place_chain(route, [s_head], LINKS[:1]).s[:, 0]
    assert s[1] == pytest.approx(first_behind(position, s_head, 2.86, polyline_special(xy)),
                                 abs=1e-9)
    assert s[1] == pytest.approx(57.592, abs=1e-3)
    assert first_behind(position, s_head, 2.86) == pytest.approx(53.992, abs=1e-3)


@pytest.mark.parametrize('seed', range(6))
def test_handles_on_random_line_and_arc_paths(seed):
    rng = np.random.default_rng(100 + seed)
    specs, segs, total = random_pieces(rng)
    route = Route.from_pieces(specs)
    assert route.length == pytest.approx(total, abs=1e-9)
    heads = np.concatenate(([route.length], rng.uniform(0.0, route.length, 5)))
    placed = place_chain(route, heads, LINKS)
    position = pieces_eval(segs)
    for j, s_head in enumerate(heads):
        expected = position(reference_chain(position, s_head, LINKS, pieces_special(segs)))
        assert np.abs(placed.positions[:, j] - expected).max() < TOL_POS


def spiral_eval(center, pitch, theta0, theta1):
    """X(u) of a spiral piece by its own closed forms: theta from the arc length by bisection."""
    b = pitch / (2.0 * math.pi)

    def arc(theta):
        return 0.5 * abs(b) * (theta * np.sqrt(1.0 + theta * theta) + np.arcsinh(theta))

    sign = 1.0 if theta1 > theta0 else -1.0

    def point(u):
        target = arc(theta0) + sign * np.asarray(u, dtype=float)
        lo, hi = np.zeros(target.shape), np.full(target.shape, max(theta0, theta1) + 1.0)
        for _ in range(64):           # 2^-64 of the bracket: round-off
            mid = 0.5 * (lo + hi)
            low = arc(mid) < target
            lo, hi = np.where(low, mid, lo), np.where(low, hi, mid)
        theta = 0.5 * (lo + hi)
        return np.asarray(center) + (b * theta)[..., None] * np.stack(
            [np.cos(theta), np.sin(theta)], axis=-1)
    return point, abs(arc(theta1) - arc(theta0))


@pytest.mark.parametrize('pitch', [1.2, -0.8])
def test_handles_on_a_path_with_a_spiral_piece_and_corners(pitch):
    """A line, an outward spiral piece (a corner at each end), a line: against the brute force."""
    spiral_at, length = spiral_eval((1.0, 2.0), pitch, 3.0, 14.0)
    p0, p1 = spiral_at(np.array([0.0, length]))
    a, e = p0 + np.array([-4.0, -3.0]), p1 + np.array([2.0, -6.0])
    route = Route.from_pieces([LineSpec(tuple(a), tuple(p0)),
                               SpiralSpec((1.0, 2.0), pitch, 3.0, 14.0),
                               LineSpec(tuple(p1), tuple(e))])
    first = np.hypot(*(p0 - a))
    segs_end = first + length

    def position(s):
        s = np.asarray(s, dtype=float)
        out = np.empty(s.shape + (2,))
        on_first, on_last = s < first, s >= segs_end
        out[on_first] = a + s[on_first][:, None] * (p0 - a) / first
        out[on_last] = p1 + (s[on_last] - segs_end)[:, None] * (e - p1) / np.hypot(*(e - p1))
        middle = ~on_first & ~on_last
        out[middle] = spiral_at(s[middle] - first)
        return out

    heads = np.linspace(first + 1.0, route.length, 5)
    placed = place_chain(route, heads, LINKS)
    for j, s_head in enumerate(heads):
        expected = position(reference_chain(position, s_head, LINKS))
        assert np.abs(placed.positions[:, j] - expected).max() < TOL_POS


def test_a_spiral_piece_path_is_the_coil_in():
    """A spiral piece from theta = 200 to the centre: the contest's coil-in, shifted in s."""
    scenario = coil_in()
    route = Route.from_pieces([SpiralSpec((0.0, 0.0), 0.55, 200.0, 0.0)])
    b = 0.55 / (2.0 * math.pi)
    shift = float(spiral.arc_length(200.0, b) - spiral.arc_length(32.0 * math.pi, b))
    times = np.linspace(0.0, 412.0, 60)
    placed = place_chain(route, shift + times, scenario.geometry.link_lengths())
    assert np.abs(placed.positions - scenario.state(times).positions).max() < TOL_POS
    assert (placed.piece == 0).all()


def test_the_turnaround_as_pieces_is_the_turnaround():
    """Coil-in spiral, the two arcs, the coil-out spiral (a negative pitch): the same chain."""
    scenario = turnaround()
    curve = scenario.turnaround
    b = 1.7 / (2.0 * math.pi)
    arcs = [ArcSpec(tuple(a.center), a.radius, a.start_angle, a.sweep_angle)
            for a in curve.arcs]
    route = Route.from_pieces([SpiralSpec((0.0, 0.0), 1.7, 150.0, curve.entry_theta), *arcs,
                               SpiralSpec((0.0, 0.0), -1.7, curve.exit_theta, 150.0)])
    shift = float(spiral.arc_length(150.0, b) - spiral.arc_length(curve.entry_theta, b))
    times = np.linspace(-100.0, 100.0, 41)
    placed = place_chain(route, shift + times, scenario.geometry.link_lengths())
    assert np.abs(placed.positions - scenario.state(times).positions).max() < TOL_POS
    assert np.array_equal(placed.piece, scenario.state(times).segments)
    assert scenario.route.pieces == route.pieces


def test_evaluation_against_closed_forms():
    arc = Route.from_pieces([ArcSpec((1.0, 2.0), 2.0, 0.5, -3.0)])
    u = np.array([0.0, 1.0, 6.0])
    a = 0.5 - u / 2.0
    assert np.allclose(arc.position(u), np.stack([1 + 2 * np.cos(a), 2 + 2 * np.sin(a)], -1),
                       rtol=0, atol=1e-14)
    assert np.allclose(arc.tangent(u), np.stack([np.sin(a), -np.cos(a)], -1), atol=1e-14)
    assert arc.turning(np.array([6.0]))[0] == pytest.approx(3.0, abs=1e-14)
    out = Route.from_pieces([SpiralSpec((1.0, 0.0), 2.0, 1.0, 5.0)])
    theta = 3.0
    s = float(spiral.arc_length(theta, 1.0 / math.pi) - spiral.arc_length(1.0, 1.0 / math.pi))
    r = theta / math.pi
    assert np.allclose(out.position(s), [1.0 + r * math.cos(theta), r * math.sin(theta)],
                       rtol=0, atol=1e-13)
    zigzag = Route.from_points([(0, 0), (1, 0), (1, 1), (2, 1), (2, 0)])
    assert zigzag.turning(np.array([0.5, 1.5, 2.5, 3.5])).tolist() == pytest.approx(
        [0.0, math.pi / 2, math.pi, 3 * math.pi / 2], abs=1e-15)
    assert zigzag.piece_index([-3.0, 0.0, 1.0, 3.99, 4.0]).tolist() == [0, 0, 1, 3, 3]


def test_pieces_from_messages_and_dicts():
    """PathPiece-like objects (points with .x, .y) and dicts give the same route."""
    def point(x, y):
        return SimpleNamespace(x=x, y=y, z=0.0)
    msg = SimpleNamespace(kind=1, start=point(0, 0), end=point(0, 0), center=point(0.0, 1.0),
                          radius=1.0, start_angle=-math.pi / 2, sweep_angle=math.pi,
                          pitch=0.0, theta_start=0.0, theta_end=0.0)
    line = {'kind': 0, 'start': (0.0, 2.0), 'end': (-3.0, 2.0)}
    route = Route.from_pieces([msg, line])
    assert route.length == pytest.approx(math.pi + 3.0, abs=1e-14)
    assert np.allclose(route.end, [-3.0, 2.0], atol=1e-15)


@pytest.mark.parametrize('points, reason', [
    ([(0, 0)], 'at least two distinct points'),
    ([(1, 1), (1, 1), (1, 1)], 'at least two distinct points'),
    ([(0, 0), (float('nan'), 1)], 'point 1 has a NaN or infinite'),
    ([(0, 0), (1, 0), (float('inf'), 1)], 'point 2 has a NaN or infinite'),
    ([(0, 0), (2e6, 0)], 'point 1 is beyond the coordinate range'),
    ([(0, 0, 0), (1, 0, 0)], 'an (N, 2) array'),
    ([('a', 0), (1, 0)], 'array of numbers'),
    ([(0, 0), (60000, 0), (60000, 60000)], 'longer than the cap of 100000 m'),
])
def test_bad_polylines_are_refused_with_the_reason(points, reason):
    with pytest.raises(ValueError, match=reason.replace('(', r'\(').replace(')', r'\)')):
        Route.from_points(points)


def test_too_many_points_are_refused():
    xy = np.stack([np.arange(100001.0) * 1e-3, np.zeros(100001)], axis=-1)
    with pytest.raises(ValueError, match='at most 100000 points'):
        Route.from_points(xy)


@pytest.mark.parametrize('pieces, reason', [
    ([], 'at least one piece'),
    ([{'kind': 7}], 'piece 0: unknown piece kind 7'),
    ([{'kind': 0, 'start': (0, 0)}], "piece 0: no field 'end'"),
    ([LineSpec((0, 0), (1, 0)), LineSpec((1, 0.01), (2, 0))], 'pieces 0 and 1 do not join'),
    ([ArcSpec((0, 0), 0.0005, 0.0, 1.0)], 'radius must be in'),
    ([ArcSpec((0, 0), 1.0, 0.0, 7.0)], r'0 < \|sweep_angle\| <= 2 pi'),
    ([ArcSpec((0, 0), 1.0, 0.0, 0.0)], r'0 < \|sweep_angle\| <= 2 pi'),
    ([SpiralSpec((0, 0), 0.01, 5.0, 1.0)], r'\|pitch\| must be in'),
    ([SpiralSpec((0, 0), 1.0, 5.0, 5.0)], 'theta_start != theta_end'),
    ([SpiralSpec((0, 0), 1.0, -1.0, 5.0)], 'theta_start must be in'),
    ([LineSpec((0, 0), (float('nan'), 0))], 'end.x must be in'),
])
def test_bad_pieces_are_refused_with_the_reason(pieces, reason):
    with pytest.raises(ValueError, match=reason):
        Route.from_pieces(pieces)


def _hairpin(interior_deg, leg=10.0):
    a = math.radians(180.0 - interior_deg)
    return Route.from_points([(0, 0), (leg, 0), (leg + 6 * math.cos(a), 6 * math.sin(a))])


@pytest.mark.parametrize('interior_deg', [20.0, 60.0, 85.0])
def test_a_turn_the_chain_cannot_follow_is_refused_with_time_and_handle(interior_deg):
    """
    Past a corner of interior angle alpha < 90 degrees the handle behind the head leaps.

    With the head e < d past the corner the first point at the spacing is on the first leg,
    d cos(alpha) + sqrt(d^2 - e^2 sin^2 alpha) behind the corner; at e = d the corner itself is
    at the spacing: the handle jumps 2 d cos(alpha) forward, at t = (10 m + d) / v.
    """
    d, v = 2.0, 0.5
    with pytest.raises(ChainError) as error:
        check_followable(_hairpin(interior_deg), [d, 1.0, 1.0], v)
    text = str(error.value)
    assert text.startswith(f'at t = {(10.0 + d) / v:.6g} s handle 1:'), text
    leap = float(text.split(' leaps ')[1].split(' m ')[0])
    assert leap == pytest.approx(2 * d * math.cos(math.radians(interior_deg)), rel=2e-3)


@pytest.mark.parametrize('interior_deg', [90.0, 120.0, 175.0])
def test_turns_up_to_a_right_angle_are_followed(interior_deg):
    check_followable(_hairpin(interior_deg), [2.0, 1.0, 1.0], 1.0)


def test_a_link_spanning_more_than_a_right_angle_is_followed_but_not_certified():
    """
    A U-turn of radius 1 m with 1.65 m links: followed, not certified from a quarter turn on.

    The stretch of the first link turns by the head's angle round the arc while the second
    handle is still on the straight (its chord to the arc start is r sqrt 2 < 1.65 m at a
    quarter turn), so the certificate fails at s = 10 + pi / 2.
    """
    r, v = 1.0, 0.5
    u_turn = Route.from_pieces([LineSpec((-10, 0), (0, 0)),
                                ArcSpec((0, r), r, -math.pi / 2, math.pi),
                                LineSpec((0, 2 * r), (-10, 2 * r))])
    found = check_followable(u_turn, np.full(8, 1.65), v)
    assert not found.monotone and found.handle == 1
    assert found.time == pytest.approx((10.0 + r * math.pi / 2) / v, abs=1e-6)
    assert found.turning == pytest.approx(math.pi / 2, abs=1e-6)
    with pytest.raises(ChainError, match='turns by 1.57 rad, more than a right angle'):
        found.require_monotone()


def test_a_walk_that_finds_no_point_names_the_time_index_and_handle(monkeypatch):
    """Near the centre of a tight spiral the link's stretch turns by more than pi / 2."""
    coil = Route.from_pieces([SpiralSpec((0.0, 0.0), 0.5, 30.0, 0.0)])
    place_chain(coil, [1.0, coil.length], [1.0])
    monkeypatch.setattr(walk, 'MAX_STEPS', 1)
    with pytest.raises(ChainError, match='at time index 1 handle 1: no point 1 m'):
        place_chain(coil, [1.0, coil.length], [1.0])


def test_route_scenario_speeds_are_the_finite_differences():
    rng = np.random.default_rng(7)
    specs, _, _ = random_pieces(rng, 8)
    route = Route.from_pieces(specs)
    scenario = route_scenario(route, 0.8, BenchGeometry(n_benches=6))
    times = np.linspace(0.3, scenario.t_default[1] - 0.3, 25)
    h = 1e-6
    state = scenario.state(times)
    ahead, behind = scenario.state(times + h), scenario.state(times - h)
    fd = (ahead.positions - behind.positions) / (2.0 * h)
    # central differences: error ~ h^2 |x'''| except where a handle crosses a corner
    close = np.abs(state.velocities - fd).max(axis=-1) < 1e-5
    assert close.mean() > 0.97
    assert np.allclose(state.speeds, np.hypot(*np.moveaxis(state.velocities, -1, 0)),
                       rtol=1e-15, atol=0)
    late = scenario.state(scenario.t_default[1] + 5.0)
    assert (late.speeds == 0.0).all()
    assert np.allclose(late.positions[0, 0], route.end, atol=1e-12)


def test_segments_saturate_at_255():
    xy = np.stack([np.arange(400.0), np.zeros(400)], axis=-1)
    state = route_scenario(Route.from_points(xy), 1.0, BenchGeometry(n_benches=3)).state(
        [350.0])
    assert state.segments[:, 0].tolist() == [255, 255, 255, 255]
    assert place_chain(Route.from_points(xy), [350.0], [1.5]).piece[:, 0].tolist() == [
        350, 348]


def test_a_third_arc_is_data():
    """Arc 1 split in two equal halves (radii 2 : 2 : 1): the turnaround route is the same."""
    two = turnaround_route(1.7, turnaround_curve(1.7, TurnaroundShape(4.5, (2.0,))))
    three = turnaround_route(1.7, turnaround_curve(1.7, TurnaroundShape(4.5, (2.0, 2.0))))
    assert three.kinds.tolist() == [2, 1, 1, 1, 2]
    s = np.linspace(-20.0, 30.0, 101)
    assert np.allclose(two.position(s), three.position(s), rtol=0, atol=1e-12)
    assert not three.has_corners


def test_points_closer_than_the_resolution_are_one_point():
    """(0, 0) -> (5e-324, 0) is one point; a 0.5 nm step before a 10 m leg leaves one leg."""
    with pytest.raises(ValueError, match='at least two distinct points'):
        Route.from_points([(0.0, 0.0), (5e-324, 0.0)])
    route = Route.from_points([(0.0, 0.0), (0.5e-9, 0.0), (10.0, 0.0)])
    assert route.pieces == 1 and route.length == 10.0


def test_a_polyline_keeps_the_joints_and_bounds_the_points_of_a_many_turn_spiral():
    """Closed forms: the arc's points at its radius, the spiral's ends at r = b theta."""
    route = Route.from_pieces([LineSpec((0.0, 0.0), (10.0, 0.0)),
                               ArcSpec((10.0, 5.0), 5.0, -math.pi / 2, math.pi)])
    points = route.polyline()
    assert len(points) == 2 + 180                        # pi at one degree a point
    np.testing.assert_allclose(points[:2], [(0.0, 0.0), (10.0, 0.0)], atol=1e-12)
    np.testing.assert_allclose(np.hypot(points[1:, 0] - 10.0, points[1:, 1] - 5.0), 5.0,
                               atol=1e-9)
    b = 0.05 / (2 * math.pi)
    coil = Route.from_pieces([SpiralSpec((0.0, 0.0), 0.05, 4000.0, 10.0)])  # 3990 rad inward
    points = coil.polyline(most=1000)
    assert 2 <= len(points) <= 1000 + 2
    radius = np.hypot(points[:, 0], points[:, 1])
    np.testing.assert_allclose(radius[[0, -1]], [b * 4000.0, b * 10.0], rtol=1e-9)
    assert np.all(np.diff(radius) < 0.0)                 # inward all the way
