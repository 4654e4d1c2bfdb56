"""
Broad phase + SAT frame check against brute-force all-pairs checks on random chains.

And the adjacent-bench policy of ``frame_check`` (adjacent benches overlap only in the disc of
radius ``hinge_radius`` about their shared handle) on the contest's frames, with shapely.
"""

from dragon_collision.broad_phase import candidate_pairs
from dragon_collision.frame_check import check_frame
from dragon_collision.rectangles import bench_rectangles
from dragon_collision.sat import rectangle_contact
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in, turnaround
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from shapely.geometry import Point, Polygon


def random_chain(rng, geometry, max_turn):
    """Return the handles of a chain turning up to ``max_turn`` rad per hinge (it curls)."""
    turn = rng.uniform(-max_turn, max_turn, geometry.n_benches) + rng.uniform(-0.3, 0.3)
    heading = np.cumsum(turn)
    steps = geometry.link_lengths()[:, None] * np.stack([np.cos(heading), np.sin(heading)], -1)
    return np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)]) + rng.normal(size=2)


def brute_force(all_pairs, positions, geometry, margin=0.0):
    rects = bench_rectangles(positions, geometry)
    first, second = all_pairs(geometry.n_benches)
    res = rectangle_contact(rects.take(first), rects.take(second))
    hit = res.clearance < margin
    return first[hit], second[hit], res, res.clearance.min() if len(first) else np.inf


chains = st.tuples(st.integers(3, 60), st.floats(0.05, 1.2), st.integers(0, 2**32 - 1))


@settings(max_examples=80, deadline=None)
@given(chains, st.sampled_from([0.0, 0.05, 0.3]))
def test_same_contacts_and_min_clearance_as_all_pairs(all_pairs, chain, margin):
    n, max_turn, seed = chain
    geometry = BenchGeometry(n_benches=n)
    positions = random_chain(np.random.default_rng(seed), geometry, max_turn)
    check = check_frame(positions, geometry, margin=margin)
    first, second, res, least = brute_force(all_pairs, positions, geometry, margin)
    assert np.array_equal(check.bench_a, first) and np.array_equal(check.bench_b, second)
    hit = res.clearance < margin
    assert np.allclose(check.depth, margin - res.clearance[hit], atol=1e-12)
    assert np.allclose(check.normal, res.normal[hit]) and np.allclose(check.point, res.point[hit])
    assert check.min_clearance == pytest.approx(least, abs=1e-12)
    if np.isfinite(least):
        a, b = check.min_pair
        assert b - a > 1
    assert check.pairs_checked <= max(len(all_pairs(n)[0]), 1) * 4


@settings(max_examples=25, deadline=None)
@given(st.integers(3, 25), st.floats(0.2, 1.2), st.integers(0, 2**32 - 1))
def test_contacts_are_exactly_shapely_intersections(all_pairs, n, max_turn, seed):
    geometry = BenchGeometry(n_benches=n)
    positions = random_chain(np.random.default_rng(seed), geometry, max_turn)
    check = check_frame(positions, geometry)
    polys = [Polygon(c) for c in bench_rectangles(positions, geometry).corners()]
    found = set(zip(check.bench_a.tolist(), check.bench_b.tolist()))
    clear = dict(zip(zip(*all_pairs(n)), brute_force(all_pairs, positions, geometry)[2].clearance))
    for a, b in zip(*all_pairs(n)):
        if abs(clear[(a, b)]) < 1e-7:
            continue
        assert ((a, b) in found) == (polys[a].intersection(polys[b]).area > 0.0)


def test_broad_phase_keeps_every_pair_within_reach(all_pairs):
    rng = np.random.default_rng(3)
    geometry = BenchGeometry(n_benches=80)
    positions = random_chain(rng, geometry, 0.6)
    rects = bench_rectangles(positions, geometry)
    first, second = all_pairs(80)
    clearance = rectangle_contact(rects.take(first), rects.take(second)).clearance
    for reach in (0.0, 0.1, 0.7):
        kept = set(zip(*candidate_pairs(rects.center, rects.radius, reach)))
        needed = set(zip(first[clearance <= reach], second[clearance <= reach]))
        assert needed and needed <= kept
        assert len(kept) < len(first) // 4


def hinge_angles(positions):
    """Angle between consecutive benches at each inner handle, (..., H - 2) rad in [0, pi]."""
    positions = np.asarray(positions, dtype=float)
    link = np.diff(positions, axis=-2)
    cross = link[..., :-1, 0] * link[..., 1:, 1] - link[..., :-1, 1] * link[..., 1:, 0]
    dot = np.einsum('...i,...i->...', link[..., :-1, :], link[..., 1:, :])
    return np.abs(np.arctan2(cross, dot))


def hinge_radius(angle, geometry):
    """Radius (m) about the shared handle that holds the overlap of adjacent benches."""
    angle = np.asarray(angle, dtype=float)
    if np.any(~(np.abs(angle) < 0.5 * np.pi)):
        raise ValueError('hinge angles must be below 90 degrees')
    half = 0.5 * geometry.width
    return np.maximum(np.hypot(geometry.hole_offset, half), half / np.cos(angle))


@pytest.mark.parametrize('scenario, times', [
    (coil_in(), np.linspace(0.0, 412.4, 12)),
    (turnaround(), np.linspace(-100.0, 100.0, 12))])
def test_adjacent_overlap_stays_in_the_hinge_disc(scenario, times):
    """Adjacent policy: benches k and k + 1 overlap only within the disc about handle k + 1."""
    geometry = scenario.geometry
    positions = np.moveaxis(scenario.state(times).positions, 0, -2)
    angles = hinge_angles(positions)
    assert angles.max() < 0.45 * np.pi
    radius = hinge_radius(angles, geometry)
    # Far smaller than the shortest bench: the overlap never reaches the benches' other ends.
    assert radius.max() < 0.5
    corners = bench_rectangles(positions, geometry).corners()
    for f in range(len(times)):
        polys = [Polygon(c) for c in corners[f]]
        for k in range(geometry.n_benches - 1):
            lens = polys[k].intersection(polys[k + 1])
            assert lens.area > 0.0
            disc = Point(positions[f, k + 1]).buffer(radius[f, k] + 1e-9, 256)
            # buffer() is an inscribed polygon: allow its sagitta.
            assert lens.difference(disc).area < 1e-9


def test_hinge_angles_and_radius():
    positions = np.array([[0.0, 0.0], [2.86, 0.0], [2.86, 1.65], [2.86 + 1.65, 1.65]])
    assert np.allclose(hinge_angles(positions), [np.pi / 2, np.pi / 2])
    geometry = coil_in().geometry
    assert hinge_radius(0.0, geometry) == pytest.approx(np.hypot(0.275, 0.15))
    assert hinge_radius(np.radians(70.0), geometry) == pytest.approx(0.15 / np.cos(
        np.radians(70.0)))
    with pytest.raises(ValueError, match='90'):
        hinge_radius(0.5 * np.pi, geometry)


def test_bad_input():
    geometry = BenchGeometry(n_benches=3)
    positions = np.array([[0.0, 0.0], [2.86, 0.0], [2.86, 1.65], [2.86 + 1.65, 1.65]])
    with pytest.raises(ValueError, match='margin'):
        check_frame(positions, geometry, margin=-1.0)
    with pytest.raises(ValueError, match='margin'):
        check_frame(positions, geometry, margin=float('nan'))
    with pytest.raises(ValueError, match='one frame'):
        check_frame(positions[None], geometry)
    with pytest.raises(ValueError, match='reach'):
        candidate_pairs(positions, np.ones(4), -0.1)


def test_two_benches_have_no_pairs():
    geometry = BenchGeometry(n_benches=2)
    check = check_frame(np.array([[0.0, 0.0], [2.86, 0.0], [2.86, 1.65]]), geometry)
    assert check.pairs_checked == 0 and check.min_clearance == np.inf and not check.in_contact
