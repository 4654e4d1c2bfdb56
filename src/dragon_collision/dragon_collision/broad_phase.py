"""
Broad phase: candidate bench pairs from bounding circles.

A bench's bounding circle is centred on the bench centre with the half diagonal as radius.  Two
rectangles whose signed clearance is at most ``reach`` have centres at most
``radius_a + radius_b + reach`` apart (a pair of points realising the clearance lies in both
circles; overlapping rectangles share a point of both circles), so the pairs kept here are a
superset of all pairs with clearance <= reach.  ``circle_pairs`` finds them with a uniform grid
in numpy (cells as wide as the common query distance, each point against its own and the
neighbouring cells: O(n log n + pairs)), written here because scipy's k-d tree, which did this
before, costs 0.3 s to import, more than the whole coil-in search of ``dragon_answer q2``.

One frame of a short dragon (``FramePairs``, up to ALL_PAIRS_MAX benches) takes instead every
pair's centre distance in one ``scipy.spatial.distance.pdist`` call: for 223 benches its 24,753
squared distances and one comparison with limits cached per radii and reach cost less than
building and querying a k-d tree, and, having every distance, it knows the least centre
distance, an upper bound of the least clearance, without a second search.  scipy is imported
on the first ``FramePairs`` (the frame check), never by the contact search.
"""

import functools
import itertools
import math

import numpy as np

__all__ = ['candidate_pairs']

#: Up to this many benches ``FramePairs`` compares every pair (pdist's cost grows as n^2, the
#: k-d tree's as n log n; they cost the same near 400 benches here).
ALL_PAIRS_MAX = 300
#: Up to this many circles ``circle_pairs`` tests every pair (fewer numpy calls than the grid).
ALL_CIRCLES_MAX = 500
# Big circles against every point up to this many pairs, else through the grid.
_BRUTE_MAX = 200_000
# Slack (m) of the all-pairs limits: a pair exactly at the reach is never lost to rounding.
_SLACK = 1e-9


def order_statistic(values, fraction):
    """
    Return the value of rank floor(fraction (n - 1)) of ``values`` (n >= 1), a plain quantile.

    For the common radius of ``circle_pairs``, which only splits the work (the pairs do not
    depend on it): numpy's median and quantile import numpy.ma on first use (25 ms).
    """
    flat = np.ravel(values)
    k = int(fraction * (flat.size - 1))
    return float(np.partition(flat, k)[k])


def _common_radius(radius):
    """
    Return the common query radius (m) of a frame's benches for ``circle_pairs``.

    Their median, or the largest when more than an eighth are above the median; the few larger
    ones (the head bench) are queried on their own.
    """
    common = order_statistic(radius, 0.5)
    if np.count_nonzero(radius > common) > len(radius) // 8:
        common = float(radius.max())
    return common


def circle_pairs(points, radius, common, reach):
    """
    Index pairs (i < j) of circles whose gap |p_j - p_i| - r_i - r_j is at most ``reach``.

    points: (N, D) centres (m; D = 3 where the frames of several steps are lifted apart, as in
    ``_swept_pairs``); radius: (N,) m; common: m, the radius the grid's cells (2 common +
    reach wide) serve, so it need not be the largest: each larger circle (the head bench)
    looks as many cells further as its radius needs.  Up to ALL_CIRCLES_MAX circles every
    pair is tested instead.  Returns (first, second), int arrays of equal length with
    first < second, sorted by (first, second).

    >>> import numpy as np
    >>> centres = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    >>> # gaps: (0, 1) 1 - 0.8 = 0.2, (0, 2) 3 - 1.9 = 1.1, (1, 2) 2 - 1.9 = 0.1 (big circle 2)
    >>> circle_pairs(centres, np.array([0.4, 0.4, 1.5]), common=0.4, reach=0.2)
    (array([0, 1]), array([1, 2]))
    """
    points = np.asarray(points, dtype=float)
    radius = np.asarray(radius, dtype=float)
    if len(radius) <= ALL_CIRCLES_MAX:
        first, second = _all_pairs(len(radius))
    else:
        first, second = _grid_pairs(points, radius, common, reach)
    d = points[second] - points[first]
    squared = d[:, 0] * d[:, 0]
    for k in range(1, d.shape[1]):
        squared += d[:, k] * d[:, k]
    keep = np.sqrt(squared) - radius[first] - radius[second] <= reach
    first, second = first[keep], second[keep]
    if len(radius) <= ALL_CIRCLES_MAX:
        return first, second     # all pairs come in (first, second) order
    order = np.argsort(first * np.int64(len(radius)) + second, kind='stable')
    return first[order], second[order]


def _grid_pairs(points, radius, common, reach):
    """Candidate (first, second) of ``circle_pairs`` from the grid, a superset, unsorted."""
    # Widened a little: a pair exactly at the query distance is never lost to rounding.
    cell = (2.0 * common + reach) * (1.0 + 1e-9) + _SLACK
    grid = _Grid(points, cell)
    is_big = radius > common
    small, big = np.flatnonzero(~is_big), np.flatnonzero(is_big)
    first, second = grid.pairs(small, 1, half=True, among=~is_big)
    if not len(big):
        return first, second
    if len(big) * len(radius) <= _BRUTE_MAX:
        owner = np.repeat(big, len(radius))
        other = np.tile(np.arange(len(radius)), len(big))
    else:
        # Big circles look as far as the largest partner needs.
        cells = math.ceil((radius[big].max() + radius.max() + reach) * (1.0 + 1e-9) / cell)
        owner, other = grid.pairs(big, max(cells, 1), half=False)
    # Each big-big pair is seen from both ends: keep it once.
    keep = (other != owner) & (~is_big[other] | (owner < other))
    owner, other = owner[keep], other[keep]
    return (np.concatenate([first, np.minimum(owner, other)]),
            np.concatenate([second, np.maximum(owner, other)]))


class _Grid:
    """
    Points binned into cubic cells of width ``cell`` (m), sorted by cell.

    Each axis' occupied cell numbers are ranked, so the cell key (the ranks' mixed-radix
    number) stays small whatever the points' extent; a neighbouring cell's rank is looked up
    (absent: no points there).
    """

    def __init__(self, points, cell):
        index = np.floor(points / cell).astype(np.int64)
        self.index = index
        self.levels = [np.unique(index[:, d]) for d in range(index.shape[1])]
        self.stride = np.cumprod([1] + [len(u) for u in self.levels[:0:-1]])[::-1]
        key = np.zeros(len(points), dtype=np.int64)
        for d, levels in enumerate(self.levels):
            key += np.searchsorted(levels, index[:, d]) * int(self.stride[d])
        self.order = np.argsort(key, kind='stable')
        self.sorted_key = key[self.order]

    def _neighbour_keys(self, rows, cells):
        """{offset tuple: cell key of rows' cell + offset, -1 where that cell is empty}."""
        per_axis = []
        for d, levels in enumerate(self.levels):
            column = {}
            for o in range(-cells, cells + 1):
                wanted = self.index[rows, d] + o
                rank = np.searchsorted(levels, wanted)
                found = (rank < len(levels)) & (levels[np.minimum(rank, len(levels) - 1)]
                                                == wanted)
                column[o] = np.where(found, rank * int(self.stride[d]), -1)
            per_axis.append(column)
        return per_axis

    def pairs(self, rows, cells, half, among=None):
        """
        (owner, other) of points ``rows`` and the points in cells up to ``cells`` away.

        ``half``: each cell pair once (offsets lexicographically > 0, and owner < other in the
        same cell), for rows that are their own partners; ``among``: bool mask of the partners
        kept.
        """
        if len(rows) == 0:
            empty = np.zeros(0, dtype=np.intp)
            return empty, empty
        per_axis = self._neighbour_keys(rows, cells)
        owners, others = [], []
        for offset in itertools.product(range(-cells, cells + 1), repeat=len(per_axis)):
            if half and offset < (0,) * len(offset):
                continue
            key = np.zeros(len(rows), dtype=np.int64)
            valid = np.ones(len(rows), dtype=bool)
            for d, o in enumerate(offset):
                part = per_axis[d][o]
                valid &= part >= 0
                key += part
            lo = np.searchsorted(self.sorted_key, key[valid], 'left')
            hi = np.searchsorted(self.sorted_key, key[valid], 'right')
            count = hi - lo
            owner = np.repeat(rows[valid], count)
            start = np.repeat(lo - np.cumsum(count) + count, count)
            other = self.order[start + np.arange(len(owner))]
            keep = np.ones(len(owner), dtype=bool) if among is None else among[other]
            if half and not any(offset):
                keep &= owner < other
            owners.append(owner[keep])
            others.append(other[keep])
        owner, other = np.concatenate(owners), np.concatenate(others)
        if half:
            return np.minimum(owner, other), np.maximum(owner, other)
        return owner, other


def candidate_pairs(center, radius, reach=0.0, skip_adjacent=True, sort=True):
    """
    Index pairs (i < j) of circles closer than ``radius_i + radius_j + reach``.

    A superset of the bench pairs whose signed clearance is at most ``reach`` (module docstring).
    Circles of radius 0.6 m every metre along a line: neighbours overlap (left out as adjacent),
    every second one is 2 - 1.2 = 0.8 m apart, every third 1.8 m.

    >>> centres = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    >>> candidate_pairs(centres, np.full(4, 0.6), reach=0.8)
    (array([0, 1]), array([2, 3]))
    >>> candidate_pairs(centres, np.full(4, 0.6), reach=0.5)
    (array([], dtype=int64), array([], dtype=int64))

    Parameters
    ----------
    center : array_like, shape (B, 2)
        Circle centres (m): the benches' centres.
    radius : array_like, shape (B,)
        Circle radii (m): the benches' half diagonals.
    reach : float
        Largest gap (m, >= 0) between two circles kept.
    skip_adjacent : bool
        Leave out the pairs (k, k + 1), benches sharing a hinge handle.
    sort : bool
        Sort the pairs by (first, second).

    Returns
    -------
    first, second : numpy.ndarray
        Int arrays of equal length, first < second.

    Raises
    ------
    ValueError
        Shapes other than (B, 2) and (B,), a negative or non-finite reach, NaN or inf.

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
    first, second = circle_pairs(center, radius, _common_radius(radius), reach)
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
            self._squared = _pdist()(center, 'sqeuclidean')
            self._key = radius.tobytes()
        else:
            from scipy.spatial import cKDTree
            self._tree = cKDTree(center)
            self._common = _common_radius(radius)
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


@functools.lru_cache(maxsize=1)
def _pdist():
    """scipy.spatial.distance.pdist, imported on first use (its import costs 0.3 s)."""
    from scipy.spatial.distance import pdist
    return pdist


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
