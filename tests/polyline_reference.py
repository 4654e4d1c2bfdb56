"""
The chain on a polyline by the definition alone: the suite's own placement (no project code).

The head's front handle is ``s_head`` m along the polyline (before its first point: on the
straight line back along the first segment). Each following handle is the first point met
walking back along the path from the handle in front whose distance from it is the spacing:
on the handle's own segment the distance grows linearly; on each earlier segment it is a
quadratic in the segment's parameter, whose largest root in [0, 1] is the first met; on the
extension behind the first point the smallest root >= 0. Plain loops over segments, float64.
"""

import math

import numpy as np

__all__ = ['place_on_polyline']


def _head(xy, cum, s_head):
    """Return (segment index, parameter u, point) of arc length ``s_head`` (-1: the extension)."""
    if s_head < 0.0:
        direction = (xy[1] - xy[0]) / (cum[1] - cum[0])
        return -1, -s_head, xy[0] + s_head * direction
    i = min(int(np.searchsorted(cum, s_head, side='right')) - 1, len(xy) - 2)
    u = (s_head - cum[i]) / (cum[i + 1] - cum[i])
    return i, u, xy[i] + u * (xy[i + 1] - xy[i])


def _behind(xy, seg, u, point, d):
    """Return (segment, parameter, point) of the next handle at distance ``d`` behind ``point``."""
    if seg == -1:   # on the extension: straight on back
        direction = (xy[1] - xy[0]) / math.dist(xy[0], xy[1])
        return -1, u + d, xy[0] - (u + d) * direction
    length = math.dist(xy[seg], xy[seg + 1])
    if u * length >= d:
        v = u - d / length
        return seg, v, xy[seg] + v * (xy[seg + 1] - xy[seg])
    for j in range(seg - 1, -1, -1):
        a, b = xy[j], xy[j + 1]
        e = b - a
        f = a - point
        qa, qb, qc = e @ e, 2.0 * (e @ f), f @ f - d * d
        disc = qb * qb - 4.0 * qa * qc
        if disc < 0.0:
            continue
        root = (-qb + math.sqrt(disc)) / (2.0 * qa)
        if 0.0 <= root <= 1.0:
            return j, root, a + root * e
        root = (-qb - math.sqrt(disc)) / (2.0 * qa)
        if 0.0 <= root <= 1.0:
            return j, root, a + root * e
    direction = (xy[1] - xy[0]) / math.dist(xy[0], xy[1])
    f = xy[0] - point   # point(t) = xy[0] - t direction, t >= 0
    qb, qc = -2.0 * (direction @ f), f @ f - d * d
    t = (-qb + math.sqrt(qb * qb - 4.0 * qc)) / 2.0
    return -1, t, xy[0] - t * direction


def place_on_polyline(xy, s_head, links):
    """
    Return (H, 2) handle positions (m) and (H,) segment indices (-1: behind the first point).

    ``xy`` (N, 2) distinct consecutive points, ``links`` (H - 1,) spacings (m).

    >>> xy = np.array([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])
    >>> place_on_polyline(xy, 5.0, [2.0, 5.0])[0].round(12).tolist()
    [[3.0, 2.0], [3.0, 0.0], [-2.0, 0.0]]
    """
    xy = np.asarray(xy, dtype=float)
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
    seg, u, point = _head(xy, cum, float(s_head))
    positions, segments = [point], [seg]
    for d in links:
        seg, u, point = _behind(xy, seg, u, point, float(d))
        positions.append(point)
        segments.append(seg)
    return np.array(positions), np.array(segments)
