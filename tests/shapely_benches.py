"""
Benches as shapely polygons: the suite's independent check of contacts (no project collision code).

Bench k is the rectangle of its length along the line from handle k+1 (rear) to handle k (front),
extended ``hole_offset`` beyond both handles, ``width`` wide; two benches touch when their
polygons intersect. Only shapely (GEOS) decides; the positions may come from anywhere.
"""

import numpy as np

__all__ = ['bench_polygons', 'touching_pairs', 'least_distance']


def bench_polygons(positions, geometry):
    """Return one shapely Polygon per bench for handle ``positions`` (H, 2) m."""
    from shapely.geometry import Polygon
    positions = np.asarray(positions, dtype=float)
    out = []
    for k in range(positions.shape[0] - 1):
        front, rear = positions[k], positions[k + 1]
        axis = (front - rear) / np.linalg.norm(front - rear)
        normal = np.array([-axis[1], axis[0]]) * geometry.width / 2.0
        a, b = rear - geometry.hole_offset * axis, front + geometry.hole_offset * axis
        out.append(Polygon([a - normal, b - normal, b + normal, a + normal]))
    return out


def touching_pairs(positions, geometry):
    """Return the sorted (a, b) bench pairs, b >= a + 2, whose polygons intersect."""
    from shapely import STRtree
    polygons = bench_polygons(positions, geometry)
    first, second = STRtree(polygons).query(polygons, predicate='intersects')
    keep = second >= first + 2
    return sorted(zip(first[keep].tolist(), second[keep].tolist()))


def least_distance(positions, geometry):
    """Return the smallest distance (m) between non-adjacent bench polygons (0 when touching)."""
    import shapely
    polygons = bench_polygons(positions, geometry)
    n = len(polygons)
    a, b = np.triu_indices(n, k=2)
    return float(np.min(shapely.distance(np.array(polygons)[a], np.array(polygons)[b])))
