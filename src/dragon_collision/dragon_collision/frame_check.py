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
"""

from dataclasses import dataclass
import math

import numpy as np

from .broad_phase import candidate_pairs
from .rectangles import bench_rectangles
from .sat import PairContact, rectangle_contact, sat_gap, signed_clearance

# First broad-phase reach for the least clearance; ring neighbours of the base case sit about
# 0.25 m apart, so one query nearly always settles it.
_FIRST_REACH = 0.3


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
    return check_rectangles(bench_rectangles(positions, geometry), margin)


def least_of_pairs(pair_a, pair_b, gap):
    """
    Exact least signed clearance (m) of rectangle pairs (N >= 1,) and where: (index, value).

    ``gap`` is their SAT gap (``sat.sat_gap``), a lower bound with the clearance's sign, equal
    to it when overlapping: exact distances are computed only where the gap is below the best
    distance found.
    """
    k = int(gap.argmin())
    best_value = float(gap[k])
    if best_value > 0.0:
        # One exact call for the few smallest gaps, a second only if some other gap is still
        # below the best distance found.
        close = np.flatnonzero(gap <= max(2.0 * best_value, best_value + 0.02))
        done = np.zeros(len(gap), dtype=bool)
        best_value = math.inf
        while len(close):
            exact = signed_clearance(pair_a.take(close), pair_b.take(close))
            j = int(exact.argmin())
            if exact[j] < best_value:
                k, best_value = int(close[j]), float(exact[j])
            done[close] = True
            close = np.flatnonzero(~done & (gap < best_value))
    return k, best_value


def check_rectangles(rects, margin=0.0):
    """
    Check one frame of bench rectangles (leading shape (B,)), bench k joined to bench k + 1.

    The least clearance is exact over all non-adjacent pairs: the broad phase keeps every pair
    with clearance <= reach, so once the best pair found is within reach it is the global
    least; otherwise the reach is doubled and the query repeated.

    Three benches in a line along -x: the facing ends of benches 0 and 2 are bench 1's link
    (1.65 m) less two hole offsets (0.275 m) apart, 1.10 m.

    >>> from dragon_kinematics.bench import BenchGeometry
    >>> from dragon_collision.rectangles import bench_rectangles
    >>> handles = np.array([[0.0, 0.0], [-2.86, 0.0], [-4.51, 0.0], [-6.16, 0.0]])
    >>> check = check_rectangles(bench_rectangles(handles, BenchGeometry(n_benches=3)))
    >>> round(check.min_clearance, 12), check.min_pair, check.in_contact
    (1.1, (0, 2), False)
    """
    if not (np.isfinite(margin) and margin >= 0.0):
        raise ValueError('margin must be finite and >= 0, got {!r}'.format(margin))
    if rects.center.ndim != 2:
        raise ValueError('one frame of rectangles (B,) expected, got {}'.format(
            rects.center.shape[:-1]))
    radius = rects.radius
    reach = max(_FIRST_REACH, float(margin))
    reach_all = float(np.hypot(*np.ptp(rects.center, axis=0)))
    checked = 0
    while True:
        first, second = candidate_pairs(rects.center, radius, reach, sort=False)
        pair_a, pair_b = rects.take(first), rects.take(second)
        gap = sat_gap(pair_a, pair_b)
        checked += len(first)
        if len(first):
            k, best_value = least_of_pairs(pair_a, pair_b, gap)
            if best_value <= reach:
                break
        if reach >= reach_all or rects.center.shape[0] < 3:
            break
        reach = min(2.0 * reach, reach_all)
    # Contacts: clearance below the margin. Overlaps have gap == clearance < 0; for a positive
    # margin the separated pairs with gap < margin need their exact distance.
    maybe = np.flatnonzero(gap < margin)
    maybe = maybe[np.lexsort((second[maybe], first[maybe]))]
    if len(maybe):
        result = rectangle_contact(pair_a.take(maybe), pair_b.take(maybe))
    else:
        result = PairContact(np.zeros(0, bool), np.zeros(0), np.zeros(0), np.zeros((0, 2)),
                             np.zeros((0, 2)))
    hit = result.clearance < margin
    maybe = maybe[hit]
    if len(first):
        min_clearance, min_pair = best_value, (int(first[k]), int(second[k]))
    else:
        min_clearance, min_pair = float('inf'), (-1, -1)
    return FrameCheck(bench_a=first[maybe], bench_b=second[maybe],
                      depth=margin - result.clearance[hit], clearance=result.clearance[hit],
                      normal=result.normal[hit], point=result.point[hit],
                      pairs_checked=checked, min_clearance=min_clearance, min_pair=min_pair)
