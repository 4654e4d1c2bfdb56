"""
Narrow phase: separating-axis test and signed clearance for pairs of oriented rectangles.

Signed clearance of rectangles A and B (metres):

* separated: the Euclidean distance between the two solid rectangles (> 0);
* touching: 0;
* overlapping: minus the penetration depth, the length of the shortest translation of B that
  separates them.  For convex polygons in the plane that translation is along one of the four
  edge normals (the separating-axis theorem), so the depth is the smallest of the four axis
  overlaps.

Both branches tend to 0 at touching, and each is continuous in the rectangle poses, so the first
contact along a motion is a root of a continuous function.  The SAT gap (largest axis gap,
``sat_gap``) is a cheaper lower bound with the same sign and the same value when overlapping;
the search uses it to discard pairs.  Everything is vectorised over a common leading shape.
"""

from dataclasses import dataclass

import numpy as np

from .rectangles import Rectangles

__all__ = ['sat_gap']


@dataclass(frozen=True)
class PairContact:
    """
    Narrow-phase answer for pairs of rectangles, all with leading shape S.

    overlap: (*S,) bool, interiors intersect (depth > 0).  depth: (*S,) m, penetration depth,
    0 when apart.  clearance: (*S,) m, signed clearance (module docstring).  normal: (*S, 2)
    unit vector from A towards B (axis of least overlap, or along the closest points when apart).
    point: (*S, 2) m, contact point: the mean of the vertices of the overlap polygon (a point of
    the overlap, which is convex), or midway between the closest points when apart.
    """

    overlap: np.ndarray
    depth: np.ndarray
    clearance: np.ndarray
    normal: np.ndarray
    point: np.ndarray


def _dot(p, q):
    return p[..., 0] * q[..., 0] + p[..., 1] * q[..., 1]


def _axis_overlaps(a: Rectangles, b: Rectangles):
    """Overlap of the projections on the four axes u_a, v_a, u_b, v_b: (*S, 4) m and axes."""
    axes = np.stack([a.axis, a.normal, b.axis, b.normal], axis=-2)
    d = b.center - a.center
    proj_a = (np.abs(_dot(a.axis[..., None, :], axes)) * a.half_length[..., None]
              + np.abs(_dot(a.normal[..., None, :], axes)) * a.half_width[..., None])
    proj_b = (np.abs(_dot(b.axis[..., None, :], axes)) * b.half_length[..., None]
              + np.abs(_dot(b.normal[..., None, :], axes)) * b.half_width[..., None])
    centre_gap = _dot(d[..., None, :], axes)
    return proj_a + proj_b - np.abs(centre_gap), axes, centre_gap


def sat_gap(a: Rectangles, b: Rectangles):
    """
    Largest separating-axis gap (m) of pairs of rectangles: a cheap lower bound of the clearance.

    Positive exactly when separated (and then at most the true distance), 0 when touching,
    minus the penetration depth when overlapping. Written on components: with c = |u_a . u_b|
    and s = |u_a x u_b| the projection of B on u_a has half-extent l_b c + w_b s, on v_a
    l_b s + w_b c, and likewise for A on B's axes.

    Unit squares with centres 3 m apart: the gap is their distance, 2 m; 0.8 m apart they
    overlap by 0.2 m:

    >>> def square(x):
    ...     return Rectangles(np.array([x, 0.0]), np.array([1.0, 0.0]), np.array(0.5),
    ...                       np.array(0.5))
    >>> float(sat_gap(square(0.0), square(3.0)))
    2.0
    >>> round(float(sat_gap(square(0.0), square(0.8))), 12)
    -0.2

    Parameters
    ----------
    a, b : Rectangles
        The pairs, both of leading shape S.

    Returns
    -------
    numpy.ndarray
        Shape S, m.

    """
    gap_ua, gap_va, gap_ub, gap_vb = axis_gaps(
        a.axis[..., 0], a.axis[..., 1], b.axis[..., 0], b.axis[..., 1],
        b.center[..., 0] - a.center[..., 0], b.center[..., 1] - a.center[..., 1],
        a.half_length, a.half_width, b.half_length, b.half_width)
    return np.maximum(np.maximum(np.maximum(gap_ua, gap_va), gap_ub), gap_vb)


def axis_gaps(uxa, uya, uxb, uyb, dx, dy, la, wa, lb, wb):
    """
    Return the gaps (m) on the axes u_a, v_a, u_b, v_b of ``sat_gap``, in that order.

    Components: unit long axes (ux, uy), centre offset (dx, dy) = B - A, half lengths l and
    half widths w; any broadcastable shapes (``frame_check`` and ``_frame_pairs`` use the same
    operations, so their gaps equal these to the last bit).
    """
    cos_ab = np.abs(uxa * uxb + uya * uyb)
    sin_ab = np.abs(uxa * uyb - uya * uxb)
    return (np.abs(dx * uxa + dy * uya) - la - lb * cos_ab - wb * sin_ab,
            np.abs(dy * uxa - dx * uya) - wa - lb * sin_ab - wb * cos_ab,
            np.abs(dx * uxb + dy * uyb) - lb - la * cos_ab - wa * sin_ab,
            np.abs(dy * uxb - dx * uyb) - wb - la * sin_ab - wa * cos_ab)


def _point_box_offset(points, box: Rectangles):
    """Offset from the closest point of solid ``box`` to ``points`` (*S, K, 2), and that point."""
    rel = points - box.center[..., None, :]
    u = _dot(rel, box.axis[..., None, :])
    v = _dot(rel, box.normal[..., None, :])
    cu = np.clip(u, -box.half_length[..., None], box.half_length[..., None])
    cv = np.clip(v, -box.half_width[..., None], box.half_width[..., None])
    nearest = (box.center[..., None, :] + cu[..., None] * box.axis[..., None, :]
               + cv[..., None] * box.normal[..., None, :])
    return points - nearest, nearest


def separation_distance(a: Rectangles, b: Rectangles):
    """
    Euclidean distance between the solid rectangles and the closest points, zero if they meet.

    Returns (distance (*S,) m, point_a (*S, 2), point_b (*S, 2)).  For two convex polygons some
    closest pair always has a corner of one of them, so the distance is the least of the eight
    corner-to-solid-rectangle distances.
    """
    off_ab, near_b = _point_box_offset(a.corners(), b)
    off_ba, near_a = _point_box_offset(b.corners(), a)
    dist = np.concatenate([np.hypot(off_ab[..., 0], off_ab[..., 1]),
                           np.hypot(off_ba[..., 0], off_ba[..., 1])], axis=-1)
    best = dist.argmin(axis=-1)
    from_a = best < 4
    k = np.where(from_a, best, best - 4)[..., None, None]
    corner_a = np.take_along_axis(a.corners(), k, axis=-2)[..., 0, :]
    corner_b = np.take_along_axis(b.corners(), k, axis=-2)[..., 0, :]
    on_b = np.take_along_axis(near_b, k, axis=-2)[..., 0, :]
    on_a = np.take_along_axis(near_a, k, axis=-2)[..., 0, :]
    point_a = np.where(from_a[..., None], corner_a, on_a)
    point_b = np.where(from_a[..., None], on_b, corner_b)
    return np.take_along_axis(dist, best[..., None], axis=-1)[..., 0], point_a, point_b


def signed_clearance(a: Rectangles, b: Rectangles):
    """
    Signed clearance (module docstring), (*S,) m: distance apart, minus depth overlapping.

    Unit squares with centres 3 m apart are 2 m apart; 0.8 m apart they overlap by 0.2 m; a
    square turned 45 degrees reaches sqrt(1/2) m towards the other: 2 - 1/2 - sqrt(1/2).

    >>> def square(x, y, turn=0.0):
    ...     return Rectangles(np.array([x, y]), np.array([np.cos(turn), np.sin(turn)]),
    ...                       np.array(0.5), np.array(0.5))
    >>> float(signed_clearance(square(0, 0), square(3, 0)))
    2.0
    >>> round(float(signed_clearance(square(0, 0), square(0.8, 0))), 12)
    -0.2
    >>> gap = float(signed_clearance(square(0, 0), square(2, 0, np.pi / 4)))
    >>> round(gap, 12), round(2.0 - 0.5 - 0.5 ** 0.5, 12)
    (0.792893218813, 0.792893218813)
    """
    gap = sat_gap(a, b)
    dist, _, _ = separation_distance(a, b)
    return np.where(gap > 0.0, dist, gap)


def _cross(p, q):
    return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]


def _inside(points, box: Rectangles, slack=1e-12):
    rel = points - box.center[..., None, :]
    u = np.abs(_dot(rel, box.axis[..., None, :]))
    v = np.abs(_dot(rel, box.normal[..., None, :]))
    return (u <= box.half_length[..., None] + slack) & (v <= box.half_width[..., None] + slack)


def _overlap_vertex_mean(a: Rectangles, b: Rectangles):
    """
    Mean of the vertices of A intersect B, (*S, 2) m (NaN where they do not meet).

    The vertices of the intersection of two convex polygons are the corners of each inside the
    other and the crossings of their edges; their mean lies inside the (convex) intersection.
    """
    corners_a, corners_b = a.corners(), b.corners()
    p = corners_a[..., :, None, :]
    r = np.roll(corners_a, -1, axis=-2)[..., :, None, :] - p
    q = corners_b[..., None, :, :]
    s = np.roll(corners_b, -1, axis=-2)[..., None, :, :] - q
    denom = _cross(r, s)
    ok = np.abs(denom) > 1e-300
    safe = np.where(ok, denom, 1.0)
    t = _cross(q - p, s) / safe
    w = _cross(q - p, r) / safe
    hit = ok & (t >= 0.0) & (t <= 1.0) & (w >= 0.0) & (w <= 1.0)
    crossing = p + t[..., None] * r
    in_b = _inside(corners_a, b)
    in_a = _inside(corners_b, a)
    total = ((corners_a * in_b[..., None]).sum(axis=-2)
             + (corners_b * in_a[..., None]).sum(axis=-2)
             + (crossing * hit[..., None]).sum(axis=(-3, -2)))
    count = in_b.sum(axis=-1) + in_a.sum(axis=-1) + hit.sum(axis=(-2, -1))
    with np.errstate(invalid='ignore', divide='ignore'):
        return total / count[..., None]


def rectangle_contact(a: Rectangles, b: Rectangles):
    """
    Full narrow phase for pairs: overlap flag, depth, signed clearance, normal and point.

    a, b: ``Rectangles`` with the same leading shape S.  Returns ``PairContact``.

    Unit squares with centres (0, 0) and (0.8, 0.1): the projections overlap by 0.2 m on x
    and 0.9 m on y, so the depth is 0.2 m along +x, from A towards B.

    >>> def square(x, y):
    ...     return Rectangles(np.array([x, y]), np.array([1.0, 0.0]), np.array(0.5),
    ...                       np.array(0.5))
    >>> contact = rectangle_contact(square(0.0, 0.0), square(0.8, 0.1))
    >>> bool(contact.overlap), round(float(contact.depth), 12), contact.normal
    (True, 0.2, array([1., 0.]))
    """
    overlaps, axes, centre_gap = _axis_overlaps(a, b)
    k = overlaps.argmin(axis=-1)
    least = np.take_along_axis(overlaps, k[..., None], axis=-1)[..., 0]
    axis = np.take_along_axis(axes, k[..., None, None], axis=-2)[..., 0, :]
    side = np.where(np.take_along_axis(centre_gap, k[..., None], axis=-1)[..., 0] < 0.0, -1.0, 1.0)
    sat_normal = axis * side[..., None]
    sat_point = _overlap_vertex_mean(a, b)

    apart = least < 0.0
    if apart.any():
        dist, point_a, point_b = separation_distance(a, b)
    else:
        dist = np.zeros(least.shape)
        point_a = point_b = sat_point
    gap_vec = point_b - point_a
    gap_len = np.hypot(gap_vec[..., 0], gap_vec[..., 1])
    safe_len = np.where(gap_len > 0.0, gap_len, 1.0)[..., None]
    normal = np.where((apart & (gap_len > 0.0))[..., None], gap_vec / safe_len, sat_normal)
    # A grazing touch can leave no strict overlap vertex; fall back to the closest points.
    use_gap = apart | np.isnan(sat_point[..., 0])
    point = np.where(use_gap[..., None], 0.5 * (point_a + point_b), sat_point)
    return PairContact(overlap=least > 0.0, depth=np.maximum(least, 0.0),
                       clearance=np.where(apart, dist, -np.maximum(least, 0.0)),
                       normal=normal, point=point)
