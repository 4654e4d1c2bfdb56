"""
One frame of the dragon: every contact between non-adjacent benches and the least clearance.

Adjacent-bench policy: benches k and k + 1 share handle k + 1 and their end pieces always lie
on top of each other there, so the pairs (k, k + 1) are never contacts.  Their overlap stays
in the hinge region: within the radius max(sqrt(hole_offset^2 + (width / 2)^2),
(width / 2) / cos(angle)) of the shared handle, for a hinge angle (between the two benches'
directions) below 90 degrees.  Each end piece beyond a handle lies within the first radius;
the two bodies between the handles meet only in the wedge x <= 0 <= x' next to the handle,
where |x| <= (width / 2) tan(angle), hence the second.  ``test_frame_check.py`` checks the
condition on the contest's frames (shapely).

One frame costs a few dozen numpy calls, each of a few microseconds on the 223 benches, so the
check is laid out to make few of them: the benches as one (6, B) table (centre, long axis,
half length, half width); the candidate pairs of the circles' broad phase (``broad_phase.
FramePairs``); one SAT gap pass over them, with ``sat``'s operations (so the least clearance
is the same number to the last bit); exact distances only for the pairs within _FIRST_BATCH
of the least gap; contact normals and points only for the contacts (``_frame_pairs``).
"""

from dataclasses import dataclass
import functools
import math

import numpy as np

from ._frame_pairs import overlap_normal_point, pair_distance
from .broad_phase import FramePairs
from .rectangles import _check_positions, Rectangles
from .sat import rectangle_contact, signed_clearance

__all__ = ['check_frame', 'contact_edges']

# First broad-phase reach for the least clearance; ring neighbours of the base case sit about
# 0.25 m apart, so one query nearly always settles it.
_FIRST_REACH = 0.3
# Pairs whose SAT gap is within this (m) of the least gap get their exact distance first.
_FIRST_BATCH = 1e-6
# The fields of a frame without contacts (read-only: shared by every such answer).
_NO_PAIRS, _NO_VALUES, _NO_POINTS = np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros((0, 2))
for _empty in (_NO_PAIRS, _NO_VALUES, _NO_POINTS):
    _empty.flags.writeable = False


@dataclass(frozen=True)
class FrameCheck:
    """
    Contacts of one frame.

    bench_a < bench_b: (N,) int, non-adjacent benches whose signed clearance is below the
    margin; depth: (N,) m, margin - clearance (the penetration depth for margin 0);
    clearance: (N,) m; normal: (N, 2) unit, from bench_a to bench_b; point: (N, 2) m.
    pairs_checked: narrow-phase pairs tested.  min_clearance: m, the exact least signed
    clearance over ALL non-adjacent pairs (inf with fewer than three benches), reached by
    min_pair = (a, b).

    Three benches folded twice at right angles: bench 2 runs 1.65 m above bench 0, so their
    long sides are 1.65 - 2 x 0.15 = 1.35 m apart; a margin of 1.5 m reports them, 0.15 m deep.

    >>> from dragon_kinematics.bench import BenchGeometry
    >>> handles = np.array([[0.0, 0.0], [-2.86, 0.0], [-2.86, 1.65], [-1.21, 1.65]])
    >>> check = check_frame(handles, BenchGeometry(n_benches=3), margin=1.5)
    >>> check.in_contact, check.bench_a, check.bench_b, check.depth.round(12)
    (True, array([0]), array([2]), array([0.15]))
    >>> check.normal.round(12) + 0.0, round(check.min_clearance, 12)
    (array([[0., 1.]]), 1.35)
    """

    bench_a: np.ndarray
    bench_b: np.ndarray
    depth: np.ndarray
    clearance: np.ndarray
    normal: np.ndarray
    point: np.ndarray
    pairs_checked: int
    min_clearance: float
    min_pair: tuple

    @property
    def in_contact(self):
        """Tell whether any non-adjacent pair is closer than the margin."""
        return len(self.bench_a) > 0

    @property
    def depths(self):
        """Return {(bench_a, bench_b): depth m} of the contacts (``contact_edges``)."""
        return dict(zip(zip(self.bench_a.tolist(), self.bench_b.tolist()), self.depth.tolist()))


def contact_edges(before, after):
    """
    Return the contacts that began and ended between two frames checked one after the other.

    Parameters
    ----------
    before, after : dict
        {(bench_a, bench_b): depth m} of each frame (``FrameCheck.depths``).

    Returns
    -------
    began, ended : list of (bench_a, bench_b, depth)
        Sorted by pair; the depth of ``after`` for began, of ``before`` for ended.

    >>> contact_edges({(0, 8): 0.01, (3, 40): 0.02}, {(0, 8): 0.03, (1, 9): 0.005})
    ([(1, 9, 0.005)], [(3, 40, 0.02)])

    """
    began = [(a, b, after[a, b]) for a, b in sorted(after.keys() - before.keys())]
    ended = [(a, b, before[a, b]) for a, b in sorted(before.keys() - after.keys())]
    return began, ended


def check_frame(positions, geometry, margin=0.0):
    """
    Find the contacts of one frame with a broad phase and SAT.

    Parameters
    ----------
    positions : array_like, shape (H, 2)
        Handle positions (m), handle k the front handle of bench k.
    geometry : BenchGeometry
        The benches (H = geometry.n_handles).
    margin : float
        Pairs with signed clearance below it (m, >= 0) are reported (0: overlapping interiors
        only).

    Returns
    -------
    FrameCheck
        The contacts and the exact least clearance over all non-adjacent pairs (see
        ``check_rectangles``).

    Raises
    ------
    ValueError
        Positions not one frame of H finite points, a bad geometry or margin.

    Examples
    --------
    Three benches in a straight line: the facing ends of benches 0 and 2 are the link of
    bench 1 (1.65 m) less two hole offsets (0.275 m) apart, 1.10 m.

    >>> import numpy as np
    >>> from dragon_kinematics.bench import BenchGeometry
    >>> handles = np.array([[0.0, 0.0], [-2.86, 0.0], [-4.51, 0.0], [-6.16, 0.0]])
    >>> check = check_frame(handles, BenchGeometry(n_benches=3))
    >>> check.in_contact, round(check.min_clearance, 9), check.min_pair
    (False, 1.1, (0, 2))

    """
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 2:
        raise ValueError('positions must be one frame (H, 2), got {}'.format(positions.shape))
    positions = _check_positions(positions, geometry.n_handles)
    table = _table_template(geometry).copy()
    front, rear = positions[:-1], positions[1:]
    # The centres contiguous (B, 2): the broad phase's pdist copies a strided view first.
    center = 0.5 * (front + rear)
    table[0:2] = center.T
    link = rear - front
    span = np.hypot(link[:, 0], link[:, 1])
    if span.min() <= 0.0:
        raise ValueError('two handles of one bench coincide; the bench has no direction')
    np.divide(link, span[:, None], out=table[2:4].T)
    return _check_table(table, center, _bench_radius(geometry), _margin(margin))


@functools.lru_cache(maxsize=16)
def _table_template(geometry):
    """Return a (6, B) frame table of ``geometry``, its half lengths and widths filled in."""
    table = np.zeros((6, geometry.n_benches))
    table[4] = 0.5 * np.asarray(geometry.bench_lengths(), dtype=float)
    table[5] = 0.5 * geometry.width
    table.flags.writeable = False
    return table


@functools.lru_cache(maxsize=16)
def _bench_radius(geometry):
    """Bounding-circle radii (B,) m of ``geometry``'s benches (``Rectangles.radius``)."""
    table = _table_template(geometry)
    radius = np.hypot(table[4], table[5])
    radius.flags.writeable = False
    return radius


def _margin(margin):
    if not (np.isfinite(margin) and margin >= 0.0):
        raise ValueError('margin must be finite and >= 0, got {!r}'.format(margin))
    return float(margin)


def least_of_pairs(pair_a, pair_b, gap):
    """
    Exact least signed clearance (m) of rectangle pairs (N >= 1,) and where: (index, value).

    ``gap`` is their SAT gap (``sat.sat_gap``), a lower bound with the clearance's sign, equal
    to it when overlapping: exact distances are computed only where the gap is below the best
    distance found, the smallest gaps first.
    """
    return _least_exact(gap, lambda rows: signed_clearance(pair_a.take(rows), pair_b.take(rows)))


def _least_exact(gap, exact_of):
    """
    ``least_of_pairs`` with ``exact_of(rows)``: the exact clearances of the pairs ``rows``.

    Batches of the pairs whose gap is at most a level, from the least gap + _FIRST_BATCH up:
    a pair's gap equals its distance whenever a corner meets an edge of the other rectangle
    (the usual case), so the first batch nearly always settles it.  Once the best distance
    found is within the level every pair left has a gap, hence a clearance, above it;
    otherwise the next batch takes every pair below the best (at most once more).
    """
    k = int(gap.argmin())
    best_value = float(gap[k])
    level = best_value + _FIRST_BATCH
    while best_value > 0.0:
        close = np.flatnonzero(gap <= level)
        exact = exact_of(close)
        j = int(exact.argmin())
        k, best_value = int(close[j]), float(exact[j])
        if best_value <= level:
            break
        level = best_value
    return k, best_value


def check_rectangles(rects, margin=0.0):
    """
    Check one frame of bench rectangles (leading shape (B,)), bench k joined to bench k + 1.

    The least clearance is exact over all non-adjacent pairs: the broad phase keeps every pair
    with clearance <= reach, so once the best pair found is within reach it is the global
    least; otherwise one more query at the reach of the best found (or, when none was within
    reach, at the least centre distance, which bounds the clearance) settles it.

    Three benches in a line along -x: the facing ends of benches 0 and 2 are bench 1's link
    (1.65 m) less two hole offsets (0.275 m) apart, 1.10 m.

    >>> from dragon_kinematics.bench import BenchGeometry
    >>> from dragon_collision.rectangles import bench_rectangles
    >>> handles = np.array([[0.0, 0.0], [-2.86, 0.0], [-4.51, 0.0], [-6.16, 0.0]])
    >>> check = check_rectangles(bench_rectangles(handles, BenchGeometry(n_benches=3)))
    >>> round(check.min_clearance, 12), check.min_pair, check.in_contact
    (1.1, (0, 2), False)
    """
    margin = _margin(margin)
    if rects.center.ndim != 2:
        raise ValueError('one frame of rectangles (B,) expected, got {}'.format(
            rects.center.shape[:-1]))
    center = np.ascontiguousarray(rects.center, dtype=float)
    table = np.empty((6, center.shape[0]))
    table[0:2] = center.T
    table[2:4] = rects.axis.T
    table[4] = rects.half_length
    table[5] = rects.half_width
    return _check_table(table, center, np.ascontiguousarray(rects.radius, dtype=float), margin)


def _check_table(table, center, radius, margin):
    """
    ``check_rectangles`` on a (6, B) table of rows cx, cy, ux, uy, half length, half width.

    center: (B, 2) m, the table's first two rows; radius: (B,) m, the bounding circles.
    """
    if table.shape[1] < 3:
        return FrameCheck(_NO_PAIRS, _NO_PAIRS, _NO_VALUES, _NO_VALUES, _NO_POINTS, _NO_POINTS,
                          0, math.inf, (-1, -1))
    broad = FramePairs(center, radius)
    reach = max(_FIRST_REACH, margin)
    checked = 0
    while True:
        index = broad.within(reach)
        pairs = table.take(index, axis=1)
        gap = _gap(pairs)
        checked += index.shape[1]
        if index.shape[1]:
            k, least = _least_exact(gap, lambda close: pair_distance(pairs.take(close, axis=2)))
            if least <= reach:
                break
            reach = least         # every pair closer than the best found is within it
        else:
            reach = broad.farther(reach)
    first, second = index
    min_pair = (int(first[k]), int(second[k]))
    if least >= margin:           # no gap below the margin: no contact
        return FrameCheck(_NO_PAIRS, _NO_PAIRS, _NO_VALUES, _NO_VALUES, _NO_POINTS, _NO_POINTS,
                          checked, least, min_pair)
    maybe = np.flatnonzero(gap < margin)
    if not broad.all_pairs:
        maybe = maybe[np.lexsort((second[maybe], first[maybe]))]
    clearance, normal, point = _contacts(pairs.take(maybe, axis=2), gap[maybe])
    hit = clearance < margin
    if not hit.all():
        maybe, clearance, normal, point = maybe[hit], clearance[hit], normal[hit], point[hit]
    return FrameCheck(first[maybe], second[maybe], margin - clearance, clearance, normal, point,
                      checked, least, min_pair)


def _gap(pairs):
    """
    SAT gaps (N,) m of the pairs (6, 2, N): table rows x [A, B] (``sat.sat_gap``).

    ``sat.axis_gaps`` with A's and B's axes side by side: the same operations.
    """
    x, y, ux, uy, length, width = pairs
    dx, dy = x[1] - x[0], y[1] - y[0]
    cos_ab = np.abs(ux[0] * ux[1] + uy[0] * uy[1])
    sin_ab = np.abs(ux[0] * uy[1] - uy[0] * ux[1])
    other_length, other_width = length[::-1], width[::-1]
    along = np.abs(dx * ux + dy * uy) - length - other_length * cos_ab - other_width * sin_ab
    across = np.abs(dy * ux - dx * uy) - width - other_length * sin_ab - other_width * cos_ab
    return np.maximum(along, across).max(axis=0)


def _rectangles(columns, rows):
    """Return the ``Rectangles`` of table columns (6, N) at ``rows``."""
    part = columns.take(rows, axis=1)
    return Rectangles(part[0:2].T, part[2:4].T, part[4], part[5])


def _contacts(pairs, gap):
    """
    Signed clearance (M,) m, normal (M, 2) unit and point (M, 2) m of pairs (6, 2, M).

    Overlapping pairs (gap < 0, then the gap is the clearance) from their SAT axes
    (``_frame_pairs.overlap_normal_point``); separated pairs within the margin, and the rare
    overlap too thin to leave a vertex, from ``sat.rectangle_contact`` (closest points).
    """
    over = gap < 0.0
    if over.all():              # margin 0: every pair overlaps
        normal, point = overlap_normal_point(pairs)
        if not np.isnan(point[:, 0]).any():
            return gap.copy(), normal, point
    clearance = gap.copy()
    normal, point = np.full((len(gap), 2), np.nan), np.full((len(gap), 2), np.nan)
    if over.any():
        normal[over], point[over] = overlap_normal_point(pairs[:, :, over])
    rest = np.flatnonzero(~over | np.isnan(point[:, 0]))
    if len(rest):
        result = rectangle_contact(_rectangles(pairs[:, 0], rest),
                                   _rectangles(pairs[:, 1], rest))
        clearance[rest], normal[rest], point[rest] = (result.clearance, result.normal,
                                                      result.point)
    return clearance, normal, point
