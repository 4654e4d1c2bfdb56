"""
Broad phase: candidate bench pairs from bounding circles with a k-d tree.

A bench's bounding circle is centred on the bench centre with the half diagonal as radius.  Two
rectangles whose signed clearance is at most ``reach`` have centres at most
``radius_a + radius_b + reach`` apart (a pair of points realising the clearance lies in both
circles; overlapping rectangles share a point of both circles), so the pairs kept here are a
superset of all pairs with clearance <= reach.  Finding them costs about
O(n log n + pairs) per frame with ``scipy.spatial.cKDTree.query_pairs``.
"""

import numpy as np
from scipy.spatial import cKDTree

__all__ = ['candidate_pairs', 'circle_pairs']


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
