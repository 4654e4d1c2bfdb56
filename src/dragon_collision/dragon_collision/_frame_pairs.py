"""
Narrow phase of ``frame_check`` on its per-frame table: exact distances, normals and points.

Pairs come as a block (6, 2, M): the table rows (cx, cy, ux, uy, half length, half width) of
benches A (column 0) and B (column 1) of each pair.  The numbers are those of ``sat``: the
distance of ``separation_distance`` to the last bit (same operations in the same order), the
normal and overlap-vertex mean of ``rectangle_contact``.  Two forms: vectorised over many
pairs, and one pair at a time in plain Python floats for the few pairs a frame usually has
(its least clearance needs one or two exact distances, a contact frame has one or two
contacts), where the ~50 numpy calls of the vectorised form cost about 20 times the loop.
``test_frame_pairs.py`` checks both forms against ``sat`` and each other.
"""

import numpy as np

from .rectangles import _CORNER_SIGNS
from .sat import axis_gaps

__all__ = ['pair_distance', 'overlap_normal_point', 'FEW']

#: Up to this many pairs the plain-Python form is the faster.
FEW = 8

_SIGN_U, _SIGN_V = _CORNER_SIGNS[:, 0], _CORNER_SIGNS[:, 1]
_SIGNS = tuple(zip(_SIGN_U.tolist(), _SIGN_V.tolist()))
# Corner k's edge runs to corner _NEXT[k] (counter-clockwise).
_NEXT = np.array([1, 2, 3, 0])
# The normal (-uy, ux) from the rows (ux, uy).
_NORMAL_ROWS, _NORMAL_SIGNS = np.array([3, 2]), np.array([-1.0, 1.0])[:, None, None]
# The lines u = l, u = -l, v = w, v = -w of a box: the coordinate each fixes, and its sign.
_LINE_AXIS, _LINE_SIGN = np.array([0, 0, 1, 1]), np.array([1.0, -1.0, 1.0, -1.0])
# Corner containment slack (m), as ``sat._inside``.
_SLACK = 1e-12


def pair_distance(pairs):
    """
    Return the distance (M,) m between the solid rectangles of each pair, pairs (6, 2, M).

    ``sat.separation_distance``'s distance to the last bit: the least of the eight
    corner-to-solid-rectangle distances, with the same operations in the same order.
    """
    if pairs.shape[2] <= FEW:
        return _few_distances(pairs[:, 0].T.tolist(), pairs[:, 1].T.tolist())
    xy, (u, v), (center, axis, normal, half_length, half_width) = _pair_corners(pairs)
    cu = np.minimum(np.maximum(u, -half_length), half_length)[:, None]
    cv = np.minimum(np.maximum(v, -half_width), half_width)[:, None]
    off = xy - (center + cu * axis + cv * normal)
    return np.hypot(off[:, 0], off[:, 1]).min(axis=(0, 2))


def overlap_normal_point(pairs):
    """
    Return the normals (M, 2) and points (M, 2) m of overlapping pairs (6, 2, M).

    The normal is the axis of least overlap (of u_a, v_a, u_b, v_b, the first on a tie)
    turned from A towards B; the point the mean of the overlap polygon's vertices (NaN for an
    overlap too thin to leave one), as ``sat.rectangle_contact``.
    """
    if pairs.shape[2] <= FEW:
        return _few_normals_points(pairs[:, 0].T.tolist(), pairs[:, 1].T.tolist())
    a, b = pairs[:, 0], pairs[:, 1]
    dx, dy = b[0] - a[0], b[1] - a[1]
    k = np.argmax(axis_gaps(a[2], a[3], b[2], b[3], dx, dy, a[4], a[5], b[4], b[5]), axis=0)
    column = np.arange(len(k))
    axis_x = np.array([a[2], -a[3], b[2], -b[3]])[k, column]
    axis_y = np.array([a[3], a[2], b[3], b[2]])[k, column]
    side = np.where(dx * axis_x + dy * axis_y < 0.0, -1.0, 1.0)
    return np.stack([axis_x * side, axis_y * side], axis=-1), _overlap_point(pairs)


def _pair_corners(pairs):
    """
    Corners of rectangle pairs in the world and in the other rectangle's frame.

    pairs: (6, 2, M).  Returns (xy, uv, box): xy (2, 2, M, 4) m,
    [A's corners, B's] x [x, y] in ``Rectangles.corners``' order; uv the same corners along
    the other rectangle's long and short axes from its centre; box the other's (centre,
    axis, normal, half length, half width).  The operations of ``Rectangles.corners`` and
    ``sat._point_box_offset``.
    """
    own = pairs.transpose(1, 0, 2)[..., None]
    center, axis = own[:, 0:2], own[:, 2:4]
    normal = own[:, _NORMAL_ROWS] * _NORMAL_SIGNS           # (-uy, ux)
    half_length, half_width = own[:, 4:5], own[:, 5:6]
    xy = center + _SIGN_U * (half_length * axis) + _SIGN_V * (half_width * normal)
    box = (center[::-1], axis[::-1], normal[::-1], half_length[::-1, 0], half_width[::-1, 0])
    rel = xy - box[0]
    return xy, ((rel * box[1]).sum(axis=1), (rel * box[2]).sum(axis=1)), box


def _overlap_point(pairs):
    """
    ``sat._overlap_vertex_mean`` of pairs (6, 2, M), (M, 2) m.

    Summed in B's frame, where B is the box |u| <= l_b, |v| <= w_b: A's corners inside it,
    B's corners inside A, and the crossings of A's edges with the lines u = +-l_b and
    v = +-w_b that lie on B's edges.
    """
    _, (u, v), (_, _, _, half_length, half_width) = _pair_corners(pairs)
    inside = (np.abs(u) <= half_length + _SLACK) & (np.abs(v) <= half_width + _SLACK)
    ends = np.stack([half_length[0], half_width[0]])            # (2, M, 1): l_b, w_b
    start = np.stack([u[0], v[0]])                              # A's corners, B's frame
    # B's corners in its own frame are (+-l_b, +-w_b).
    corner_sum = (start * inside[0] + np.stack([_SIGN_U, _SIGN_V])[:, None] * ends
                  * inside[1]).sum(axis=-1)
    step = start[..., _NEXT] - start                            # along A's edges
    line = ends[_LINE_AXIS] * _LINE_SIGN[:, None, None]          # (4, M, 1)
    with np.errstate(divide='ignore', invalid='ignore'):
        t = (line - start[_LINE_AXIS]) / step[_LINE_AXIS]      # inf/NaN on a parallel edge
        along = start[1 - _LINE_AXIS] + t * step[1 - _LINE_AXIS]
        hit = (t >= 0.0) & (t <= 1.0) & (np.abs(along) <= ends[1 - _LINE_AXIS])
        on_line = np.where(hit, line, 0.0).sum(axis=-1)           # (4, M)
        on_edge = np.where(hit, along, 0.0).sum(axis=-1)
        mean = corner_sum + np.stack([on_line[:2].sum(axis=0) + on_edge[2:].sum(axis=0),
                                      on_edge[:2].sum(axis=0) + on_line[2:].sum(axis=0)])
        mean /= inside.sum(axis=(0, 2)) + hit.sum(axis=(0, 2))
    b = pairs[:, 1]
    return np.stack([b[0] + mean[0] * b[2] - mean[1] * b[3],
                     b[1] + mean[0] * b[3] + mean[1] * b[2]], axis=-1)


def _corners(rect):
    """Corners [(x, y)] of one rectangle (cx, cy, ux, uy, l, w), as ``Rectangles.corners``."""
    cx, cy, ux, uy, half_length, half_width = rect
    ex, ey, fx, fy = half_length * ux, half_length * uy, half_width * -uy, half_width * ux
    return [(cx + su * ex + sv * fx, cy + su * ey + sv * fy) for su, sv in _SIGNS]


def _few_distances(a_rows, b_rows):
    """``pair_distance`` one pair at a time: rows [(cx, cy, ux, uy, l, w)] of A and B."""
    off_x, off_y = [], []
    for a, b in zip(a_rows, b_rows):
        for points, box in ((_corners(a), b), (_corners(b), a)):
            cx, cy, ux, uy, half_length, half_width = box
            for x, y in points:
                rx, ry = x - cx, y - cy
                cu = min(max(rx * ux + ry * uy, -half_length), half_length)
                cv = min(max(rx * -uy + ry * ux, -half_width), half_width)
                off_x.append(x - (cx + cu * ux + cv * -uy))
                off_y.append(y - (cy + cu * uy + cv * ux))
    return np.hypot(off_x, off_y).reshape(-1, 8).min(axis=1)


def _few_normals_points(a_rows, b_rows):
    """``overlap_normal_point`` one pair at a time: rows [(cx, cy, ux, uy, l, w)]."""
    normals, points = [], []
    for a, b in zip(a_rows, b_rows):
        dx, dy = b[0] - a[0], b[1] - a[1]
        gaps = _axis_gaps(*a[2:4], *b[2:4], dx, dy, *a[4:6], *b[4:6])
        k = max(range(4), key=gaps.__getitem__)                   # the first largest
        axis_x, axis_y = ((a[2], a[3]), (-a[3], a[2]), (b[2], b[3]), (-b[3], b[2]))[k]
        side = -1.0 if dx * axis_x + dy * axis_y < 0.0 else 1.0
        normals.append((axis_x * side, axis_y * side))
        points.append(_one_overlap_point(a, b))
    return np.array(normals), np.array(points)


def _axis_gaps(uxa, uya, uxb, uyb, dx, dy, la, wa, lb, wb):
    """``sat.axis_gaps`` on floats, the same operations: [u_a, v_a, u_b, v_b] (m)."""
    cos_ab = abs(uxa * uxb + uya * uyb)
    sin_ab = abs(uxa * uyb - uya * uxb)
    return [abs(dx * uxa + dy * uya) - la - lb * cos_ab - wb * sin_ab,
            abs(dy * uxa - dx * uya) - wa - lb * sin_ab - wb * cos_ab,
            abs(dx * uxb + dy * uyb) - lb - la * cos_ab - wa * sin_ab,
            abs(dy * uxb - dx * uyb) - wb - la * sin_ab - wa * cos_ab]


def _one_overlap_point(a, b):
    """``_overlap_point`` of one pair (rows of A and B), summed in B's frame: (x, y) m."""
    bcx, bcy, bux, buy, half_length, half_width = b
    local = []                                   # A's corners in B's frame
    for x, y in _corners(a):
        rx, ry = x - bcx, y - bcy
        local.append((rx * bux + ry * buy, rx * -buy + ry * bux))
    vertices = [(pu, pv) for pu, pv in local
                if abs(pu) <= half_length + _SLACK and abs(pv) <= half_width + _SLACK]
    acx, acy, aux, auy, a_length, a_width = a
    for (x, y), (su, sv) in zip(_corners(b), _SIGNS):       # B's corners inside A
        rx, ry = x - acx, y - acy
        if (abs(rx * aux + ry * auy) <= a_length + _SLACK
                and abs(rx * -auy + ry * aux) <= a_width + _SLACK):
            vertices.append((su * half_length, sv * half_width))
    for k, (pu, pv) in enumerate(local):         # A's edges across B's edge lines
        du, dv = local[(k + 1) % 4][0] - pu, local[(k + 1) % 4][1] - pv
        for end in (half_length, -half_length):
            t = (end - pu) / du if du else -1.0
            if 0.0 <= t <= 1.0 and abs(pv + t * dv) <= half_width:
                vertices.append((end, pv + t * dv))
        for end in (half_width, -half_width):
            t = (end - pv) / dv if dv else -1.0
            if 0.0 <= t <= 1.0 and abs(pu + t * du) <= half_length:
                vertices.append((pu + t * du, end))
    if not vertices:
        return (float('nan'), float('nan'))
    mean_u = sum(p[0] for p in vertices) / len(vertices)
    mean_v = sum(p[1] for p in vertices) / len(vertices)
    return (bcx + mean_u * bux - mean_v * buy, bcy + mean_u * buy + mean_v * bux)
