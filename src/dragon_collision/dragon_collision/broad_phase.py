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


def candidate_pairs(center, radius, reach=0.0, skip_adjacent=True, sort=True):
    """
    Index pairs (i < j) of circles closer than ``radius_i + radius_j + reach``.

    center: (B, 2) m, radius: (B,) m, reach: m >= 0.  With ``skip_adjacent`` the pairs
    (k, k + 1), benches sharing a hinge handle, are left out.  Returns (first, second), int
    arrays of equal length, sorted by (first, second) when ``sort``.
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
    tree = cKDTree(center)
    # One query radius fits the common benches; the few larger ones (the head bench) are
    # queried on their own so the common radius need not be the largest.
    common = float(np.median(radius))
    big = np.flatnonzero(radius > common)
    if len(big) > len(radius) // 8:
        big, common = big[:0], float(radius.max())
    pairs = tree.query_pairs(2.0 * common + reach, output_type='ndarray')
    if len(big):
        is_big = np.zeros(len(radius), dtype=bool)
        is_big[big] = True
        pairs = pairs.reshape(-1, 2)
        pairs = pairs[~(is_big[pairs[:, 0]] | is_big[pairs[:, 1]])]
        around = tree.query_ball_point(center[big], radius[big] + radius.max() + reach)
        count = np.array([len(near) for near in around])
        owner = np.repeat(big, count)
        other = np.concatenate([np.asarray(near, dtype=np.intp) for near in around])
        # Each big-big pair is seen from both ends: keep it once.
        keep = (other != owner) & (~is_big[other] | (owner < other))
        owner, other = owner[keep], other[keep]
        extra = np.stack([np.minimum(owner, other), np.maximum(owner, other)], axis=1)
        pairs = np.concatenate([pairs, extra.astype(pairs.dtype)])
    first, second = pairs[:, 0], pairs[:, 1]    # first < second (query_pairs, and above)
    d = center[second] - center[first]
    gap = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) - radius[first] - radius[second]
    keep = gap <= reach
    if skip_adjacent:
        keep &= second - first > 1
    first, second = first[keep].astype(np.intp), second[keep].astype(np.intp)
    if sort:
        order = np.lexsort((second, first))
        first, second = first[order], second[order]
    return first, second
