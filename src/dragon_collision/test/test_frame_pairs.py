"""
The frame check's table narrow phase and broad phase against ``sat`` and brute force.

``_frame_pairs`` recomputes ``sat``'s numbers on the frame table, vectorised and one pair at a
time; ``broad_phase.FramePairs`` takes every pair's centre distance for short dragons and a k-d
tree beyond ``ALL_PAIRS_MAX`` benches.  Each form is checked against the ``sat`` functions
(themselves checked against shapely in test_sat.py), against shapely for the contact points,
and the two broad phases against each other and against all pairs.
"""

from unittest import mock

from dragon_collision import _frame_pairs, broad_phase
from dragon_collision.broad_phase import FramePairs
from dragon_collision.frame_check import _gap, check_frame
from dragon_collision.rectangles import bench_rectangles, Rectangles
from dragon_collision.sat import rectangle_contact, sat_gap, separation_distance
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from shapely.geometry import Point, Polygon


def _random_rects(rng, n, spread):
    angle = rng.uniform(0.0, 2.0 * np.pi, n)
    return Rectangles(rng.uniform(-spread, spread, (n, 2)),
                      np.stack([np.cos(angle), np.sin(angle)], axis=-1),
                      rng.uniform(0.2, 1.7, n), rng.uniform(0.05, 0.3, n))


def _block(a, b):
    """Return the (6, 2, M) pair block of ``_frame_pairs`` for rectangles a, b (M,)."""
    rows = [np.stack([getattr(r, name)[..., k] if k is not None else getattr(r, name)
                      for r in (a, b)])
            for name, k in (('center', 0), ('center', 1), ('axis', 0), ('axis', 1),
                            ('half_length', None), ('half_width', None))]
    return np.ascontiguousarray(np.stack(rows))


def _one_at_a_time(block):
    """Block (6, 2, M) -> the rows [(cx, cy, ux, uy, l, w)] of A and of B, as Python floats."""
    return block[:, 0].T.tolist(), block[:, 1].T.tolist()


@pytest.mark.parametrize('seed', range(4))
def test_distances_equal_separation_distance_to_the_last_bit(seed):
    rng = np.random.default_rng(seed)
    a, b = _random_rects(rng, 300, spread=3.0), _random_rects(rng, 300, spread=3.0)
    expected = separation_distance(a, b)[0]
    block = _block(a, b)
    assert np.array_equal(_frame_pairs.pair_distance(block), expected)          # vectorised
    assert np.array_equal(_frame_pairs._few_distances(*_one_at_a_time(block)), expected)
    assert np.array_equal(_frame_pairs.pair_distance(block[:, :, :3]), expected[:3])  # few
    assert np.array_equal(_gap(block), sat_gap(a, b))


@pytest.mark.parametrize('seed', range(4))
def test_overlap_normals_and_points_equal_rectangle_contact(seed):
    rng = np.random.default_rng(100 + seed)
    a, b = _random_rects(rng, 600, spread=0.6), _random_rects(rng, 600, spread=0.6)
    over = np.flatnonzero(sat_gap(a, b) < -1e-9)
    assert len(over) > 100
    a, b = a.take(over), b.take(over)
    expected = rectangle_contact(a, b)
    block = _block(a, b)
    for normal, point in (_frame_pairs.overlap_normal_point(block),
                          _frame_pairs._few_normals_points(*_one_at_a_time(block))):
        assert np.allclose(normal, expected.normal, rtol=0.0, atol=1e-15)
        assert np.allclose(point, expected.point, rtol=0.0, atol=1e-12)
    # The point lies in the overlap (shapely, independent of both).
    point = _frame_pairs.overlap_normal_point(block)[1]
    for i in range(0, len(over), 17):
        lens = Polygon(a.corners()[i]).intersection(Polygon(b.corners()[i]))
        assert lens.distance(Point(point[i])) <= 1e-9


def _curled_chain(rng, geometry, max_turn):
    turn = rng.uniform(-max_turn, max_turn, geometry.n_benches) + rng.uniform(-0.3, 0.3)
    heading = np.cumsum(turn)
    steps = geometry.link_lengths()[:, None] * np.stack([np.cos(heading), np.sin(heading)], -1)
    return np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)])


@pytest.mark.parametrize('reach', [0.0, 0.3, 1.5])
def test_all_pairs_and_tree_broad_phases_keep_the_same_pairs(all_pairs, reach):
    rng = np.random.default_rng(5)
    geometry = BenchGeometry(n_benches=120)
    rects = bench_rectangles(_curled_chain(rng, geometry, 0.5), geometry)
    center, radius = rects.center, rects.radius
    first, second = all_pairs(geometry.n_benches)
    gap = np.hypot(*(center[second] - center[first]).T) - radius[first] - radius[second]
    expected = set(zip(first[gap <= reach].tolist(), second[gap <= reach].tolist()))
    assert expected
    dense = FramePairs(center, radius)
    with mock.patch.object(broad_phase, 'ALL_PAIRS_MAX', 0):
        tree = FramePairs(center, radius)
    assert dense.all_pairs and not tree.all_pairs
    found = dense.within(reach)
    assert set(zip(*(f.tolist() for f in found))) == expected
    assert np.all(np.diff(found[0] * geometry.n_benches + found[1]) > 0)   # sorted
    assert set(zip(*(f.tolist() for f in tree.within(reach)))) == expected


@settings(max_examples=30, deadline=None)
@given(st.integers(3, 80), st.floats(0.05, 1.2), st.integers(0, 2**32 - 1),
       st.sampled_from([0.0, 0.3]))
def test_the_tree_path_finds_what_all_pairs_find(n, max_turn, seed, margin):
    geometry = BenchGeometry(n_benches=n)
    positions = _curled_chain(np.random.default_rng(seed), geometry, max_turn)
    dense = check_frame(positions, geometry, margin=margin)
    with mock.patch.object(broad_phase, 'ALL_PAIRS_MAX', 0):
        tree = check_frame(positions, geometry, margin=margin)
    assert np.array_equal(tree.bench_a, dense.bench_a)
    assert np.array_equal(tree.bench_b, dense.bench_b)
    assert np.array_equal(tree.depth, dense.depth) and np.array_equal(tree.point, dense.point)
    assert tree.min_clearance == dense.min_clearance


def test_a_long_dragon_takes_the_tree_and_matches_all_pairs(all_pairs):
    geometry = BenchGeometry(n_benches=broad_phase.ALL_PAIRS_MAX + 60)
    positions = coil_in(geometry=geometry).state(np.array([300.0])).positions[:, 0]
    check = check_frame(positions, geometry, margin=0.3)
    rects = bench_rectangles(positions, geometry)
    first, second = all_pairs(geometry.n_benches)
    res = rectangle_contact(rects.take(first), rects.take(second))
    hit = res.clearance < 0.3
    assert hit.sum() > 100
    assert np.array_equal(check.bench_a, first[hit])
    assert np.array_equal(check.bench_b, second[hit])
    assert np.allclose(check.depth, 0.3 - res.clearance[hit], rtol=0.0, atol=1e-12)
    assert check.min_clearance == res.clearance.min()
