"""
Broad phase: candidate bench pairs from bounding circles.

A bench's bounding circle is centred on the bench centre with the half diagonal as radius.  Two
rectangles whose signed clearance is at most ``reach`` have centres at most
``radius_a + radius_b + reach`` apart (a pair of points realising the clearance lies in both
circles; overlapping rectangles share a point of both circles), so the pairs kept here are a
superset of all pairs with clearance <= reach.  Finding them costs about
O(n log n + pairs) per frame with ``scipy.spatial.cKDTree.query_pairs``.

One frame of a short dragon (``FramePairs``, up to ALL_PAIRS_MAX benches) takes instead every
pair's centre distance in one ``scipy.spatial.distance.pdist`` call: for 223 benches its 24,753
squared distances and one comparison with limits cached per radii and reach cost less than
building and querying a k-d tree, and, having every distance, it knows the least centre
distance, an upper bound of the least clearance, without a second search.
"""

import functools
import math

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist

__all__ = ['ALL_PAIRS_MAX', 'candidate_pairs', 'circle_pairs', 'FramePairs']

#: Up to this many benches ``FramePairs`` compares every pair (pdist's cost grows as n^2, the
#: k-d tree's as n log n; they cost the same near 400 benches here).
ALL_PAIRS_MAX = 300
# Slack (m) of the all-pairs limits: a pair exactly at the reach is never lost to rounding.
_SLACK = 1e-9


def circle_pairs(points, radius, common, reach):
    """
    Index pairs (i < j) of circles whose gap |p_j - p_i| - r_i - r_j is at most ``reach``.

    points: (N, D) centres (m; D = 3 where the frames of several steps are lifted apart, as in
    ``_swept_pairs``); radius: (N,) m; common: m, the radius one k-d tree ``query_pairs`` at
    2 common + reach serves, so it need not be the largest: each larger circle (the head
    bench) is queried on its own with ``query_ball_point``.  Returns (first, second), int
    arrays of equal length with first < second, in the tree's order.

    >>> import numpy as np
    >>> centres = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    >>> # gaps: (0, 1) 1 - 0.8 = 0.2, (0, 2) 3 - 1.9 = 1.1, (1, 2) 2 - 1.9 = 0.1 (big circle 2)
    >>> circle_pairs(centres, np.array([0.4, 0.4, 1.5]), common=0.4, reach=0.2)
    (array([0, 1]), array([1, 2]))
    """
    tree = cKDTree(points)
    pairs = tree.query_pairs(2.0 * common + reach, output_type='ndarray').reshape(-1, 2)
    is_big = radius > common
    big = np.flatnonzero(is_big)
    if len(big):
        pairs = pairs[~(is_big[pairs[:, 0]] | is_big[pairs[:, 1]])]
        around = tree.query_ball_point(points[big], radius[big] + radius.max() + reach)
        count = np.array([len(near) for near in around])
        owner = np.repeat(big, count)
        other = np.concatenate([np.asarray(near, dtype=np.intp) for near in around])
        # Each big-big pair is seen from both ends: keep it once.
        keep = (other != owner) & (~is_big[other] | (owner < other))
        owner, other = owner[keep], other[keep]
        extra = np.stack([np.minimum(owner, other), np.maximum(owner, other)], axis=1)
        pairs = np.concatenate([pairs, extra.astype(pairs.dtype)])
    first, second = pairs[:, 0], pairs[:, 1]    # first < second (query_pairs, and above)
    d = points[second] - points[first]
    squared = d[:, 0] * d[:, 0]
    for k in range(1, d.shape[1]):
        squared += d[:, k] * d[:, k]
    keep = np.sqrt(squared) - radius[first] - radius[second] <= reach
    return first[keep], second[keep]


def candidate_pairs(center, radius, reach=0.0, skip_adjacent=True, sort=True):
    """
    Index pairs (i < j) of circles closer than ``radius_i + radius_j + reach``.

    center: (B, 2) m, radius: (B,) m, reach: m >= 0.  With ``skip_adjacent`` the pairs
    (k, k + 1), benches sharing a hinge handle, are left out.  Returns (first, second), int
    arrays of equal length, sorted by (first, second) when ``sort``.

    Circles of radius 0.6 m every metre along a line: neighbours overlap (left out as
    adjacent), every second one is 2 - 1.2 = 0.8 m apart, every third 1.8 m.

    >>> centres = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    >>> candidate_pairs(centres, np.full(4, 0.6), reach=0.8)
    (array([0, 1]), array([2, 3]))
    >>> candidate_pairs(centres, np.full(4, 0.6), reach=0.5)
    (array([], dtype=int64), array([], dtype=int64))
    """
    center = np.asarray(center, dtype=float)
    radius = np.asarray(radius, dtype=float)
    if center.ndim != 2 or center.shape[1] != 2 or radius.shape != center.shape[:1]:
        raise ValueError('center must be (B, 2) and radius (B,), got {} and {}'.format(
            center.shape, radius.shape))
    if not (np.isfinite(reach) and reach >= 0.0):
        raise ValueError('reach must be finite and >= 0, got {!r}'.format(reach))
    if not (np.all(np.isfinite(center)) and np.all(np.isfinite(radius))):
        raise ValueError('center and radius must be finite')
    if len(radius) < 2:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty
    # One query radius fits the common benches (the median); the few larger ones (the head
    # bench) are queried on their own, unless there are many of them.
    common = float(np.median(radius))
    if np.count_nonzero(radius > common) > len(radius) // 8:
        common = float(radius.max())
    first, second = circle_pairs(center, radius, common, reach)
    if skip_adjacent:
        keep = second - first > 1
        first, second = first[keep], second[keep]
    first, second = first.astype(np.intp), second.astype(np.intp)
    if sort:
        order = np.lexsort((second, first))
        first, second = first[order], second[order]
    return first, second


class FramePairs:
    """
    Candidate pairs of one frame at any reach: the circles' broad phase, queried repeatedly.

    center: (B, 2) m, radius: (B,) m.  ``within(reach)`` returns [first, second] (2, N), the
    non-adjacent pairs i < j with |c_i - c_j| <= r_i + r_j + reach (a superset beyond
    ALL_PAIRS_MAX benches), sorted by (first, second) up to ALL_PAIRS_MAX benches;
    ``farther(reach)`` a larger reach at which some pair is a candidate (when none is at
    ``reach``).

    Circles of radius 0.6 m every metre along a line: benches 0 and 2 are 2 - 1.2 = 0.8 m
    apart, 0 and 3 1.8 m.

    >>> pairs = FramePairs(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]),
    ...                    np.full(4, 0.6))
    >>> pairs.within(0.8), pairs.farther(0.5)
    (array([[0, 1],
           [2, 3]]), 2.0)
    """

    def __init__(self, center, radius):
        self.center, self.radius = center, radius
        self.all_pairs = len(radius) <= ALL_PAIRS_MAX
        if self.all_pairs:
            self._squared = pdist(center, 'sqeuclidean')
            self._key = radius.tobytes()
        else:
            self._tree = cKDTree(center)
            # One query radius for the common benches; the few larger ones (the head) on their
            # own (as candidate_pairs).
            self._common = float(np.median(radius))
            if np.count_nonzero(radius > self._common) > len(radius) // 8:
                self._common = float(radius.max())
            self._big = np.flatnonzero(radius > self._common)

    def within(self, reach):
        """
        Return the candidate pairs at ``reach`` (m): (2, N) int, first and second (docstring).

        One array, so a table's columns of both benches of every pair come in one ``take``.
        """
        if self.all_pairs:
            rows = np.flatnonzero(self._squared <= _squared_limit(self._key, float(reach)))
            return _all_pairs(len(self.radius)).take(rows, axis=1)
        pairs = self._tree.query_pairs(2.0 * self._common + reach + _SLACK,
                                       output_type='ndarray')
        first, second = pairs[:, 0], pairs[:, 1]
        keep = second - first > 1
        if len(self._big):
            big = np.zeros(len(self.radius), dtype=bool)
            big[self._big] = True
            keep &= ~(big[first] | big[second])
            extra = self._big_pairs(reach, big)
            first = np.concatenate([first[keep], extra[0]])
            second = np.concatenate([second[keep], extra[1]])
        else:
            first, second = first[keep], second[keep]
        return np.stack([first, second]).astype(np.intp)

    def _big_pairs(self, reach, big):
        """Pairs of the larger benches ``big`` (bool mask) within their circles' reach."""
        around = self._tree.query_ball_point(
            self.center[self._big], self.radius[self._big] + self.radius.max() + reach + _SLACK)
        owner = np.repeat(self._big, [len(near) for near in around])
        other = np.concatenate([np.asarray(near, dtype=np.intp) for near in around])
        # Each big-big pair is seen from both ends: keep it once; no adjacent pairs.
        keep = (np.abs(other - owner) > 1) & (~big[other] | (owner < other))
        owner, other = owner[keep], other[keep]
        gap = (np.hypot(*(self.center[other] - self.center[owner]).T)
               - self.radius[owner] - self.radius[other])
        keep = gap <= reach + _SLACK
        return np.minimum(owner, other)[keep], np.maximum(owner, other)[keep]

    def farther(self, reach):
        """
        Return a reach (m) above ``reach`` with at least one candidate pair (three benches up).

        All pairs: the least centre distance over non-adjacent pairs (that pair's circle gap
        is below it).  Tree: twice ``reach``, at most the diagonal of the centres' box.
        """
        if self.all_pairs:
            squared = np.where(np.isnan(_radius_sums(self._key)), np.inf, self._squared)
            return math.sqrt(float(squared.min()))
        reach_all = float(np.hypot(*np.ptp(self.center, axis=0)))
        return min(max(2.0 * reach, 1e-3), reach_all)


@functools.lru_cache(maxsize=4)
def _all_pairs(n):
    """Return all pairs i < j of n benches in pdist's condensed order, (2, P) read-only."""
    pairs = np.array(np.triu_indices(n, 1))
    pairs.flags.writeable = False
    return pairs


@functools.lru_cache(maxsize=8)
def _radius_sums(radius_bytes):
    """radius_i + radius_j (m) over ``_all_pairs``, NaN for adjacent pairs (never candidates)."""
    radius = np.frombuffer(radius_bytes)
    first, second = _all_pairs(len(radius))
    sums = radius[first] + radius[second]
    sums[second == first + 1] = np.nan
    sums.flags.writeable = False
    return sums


@functools.lru_cache(maxsize=8)
def _squared_limit(radius_bytes, reach):
    """(radius_i + radius_j + reach)^2 (m^2) over ``_all_pairs``, NaN for adjacent pairs."""
    limit = np.square(_radius_sums(radius_bytes) + (reach + _SLACK))
    limit.flags.writeable = False
    return limit
