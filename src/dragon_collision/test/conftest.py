"""Shared brute force of the collision tests: every non-adjacent pair, no broad phase."""

from dragon_collision.rectangles import bench_rectangles
import numpy as np
import pytest


def _all_pairs(n):
    """Return (first, second): every pair of n benches but the adjacent ones, i + 1 < j."""
    first, second = np.triu_indices(n, k=2)
    return first.astype(np.intp), second.astype(np.intp)


@pytest.fixture(scope='session')
def all_pairs():
    """Give the brute-force pair list, a function of the number of benches (``_all_pairs``)."""
    return _all_pairs


def _circle_gaps(scenario, times):
    """
    Rectangles and bounding-circle gaps of every non-adjacent pair at ``times`` (T,).

    Returns (rects, first, second, gap (T, pairs)); a positive circle gap is a positive lower
    bound of the clearance, so only pairs with a small gap need an exact test.
    """
    positions = np.moveaxis(scenario.state(times).positions, 0, -2)
    rects = bench_rectangles(positions, scenario.geometry)
    first, second = _all_pairs(scenario.geometry.n_benches)
    centre, radius = rects.center, rects.radius
    gap = (np.hypot(*np.moveaxis(centre[:, second] - centre[:, first], -1, 0))
           - radius[:, first] - radius[:, second])
    return rects, first, second, gap


@pytest.fixture
def circle_gaps():
    """Give the all-pairs bounding-circle brute force, a function of (scenario, times)."""
    return _circle_gaps
