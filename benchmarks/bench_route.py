"""
Benchmark of routes of your own: one frame on long polylines, its scaling, and first contact.

Run: make bench, or scripts/ros_env.sh python benchmarks/bench_route.py

1. One frame of the contest's 224 handles on a 10,000-vertex polyline (a 500 m meander, the
   whole chain on it): ``chain.place_chain`` (``core_workloads.place_function``, which falls
   back to the older trees' ``route_chain.place_on_route``) against a naive placement written
   here, each handle by a scan of every segment of the path (all circle-segment intersections,
   the first one behind kept), vectorised over the segments. Target: >= FRAME_RATIO_TARGET x
   faster, the same handles to 1e-9 m.
2. The cost of a frame against the number of vertices, the same meander with 1,000 to 100,000
   vertices: log-log slope <= SLOPE_TARGET (a frame must not grow with the vertices).
3. ``first_contact_on_route`` on a 100 m polyline loop that brings the head back across its own
   body, against the all-pairs search (every pair all along, ``use_repeats=False``): the same
   contact, >= CONTACT_RATIO_TARGET x faster.
4. A 100,000-pose ``nav_msgs/Path`` (the most a path may have) from its serialized bytes to its
   (x, y) positions, as the kinematics node takes the ``path`` topic: ``dragon_ros.cdr.
   decode_path_points`` against rclpy's ``deserialize_message`` and a list of the positions
   (what the node did before, holding the GIL). The same positions, >= DECODE_RATIO_TARGET x
   faster.

Ratios are taken in one process, best of several runs (ours and its yardstick in turn, round
after round); exit status 1 on a missed target.  What each catches: 1. our frame 5x slower than
now (122x here; 82x on the issue's machine); 2. a frame that walks the vertices (slope 0.14);
3. the repeat reduction of the route search lost (2.0x here, 1.6x on the issue's machine);
4. the node's path decoding going through rosidl messages again.
"""

import math
import sys

from core_workloads import meander, place_function
from dragon_collision.route_contact import first_contact_on_route
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.route import Route
from dragon_kinematics.scenarios import route_scenario
import numpy as np
from yardsticks import best_of, interleaved_best

FRAME_RATIO_TARGET = 10.0
SLOPE_TARGET = 0.3
CONTACT_RATIO_TARGET = 1.5
DECODE_RATIO_TARGET = 100.0
LINKS = BenchGeometry().link_lengths()


def naive_frame(xy, s_head, links):
    """Each handle by every segment's circle intersections: the first point behind (m)."""
    seg = np.diff(xy, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    direction = seg / lengths[:, None]
    start_s = np.concatenate(([0.0], np.cumsum(lengths)[:-1]))
    j = min(np.searchsorted(start_s, s_head, 'right') - 1, len(lengths) - 1)
    front = xy[j] + (s_head - start_s[j]) * direction[j]
    s_front, out = s_head, [front]
    for d in links:
        w = xy[:-1] - front
        b = np.einsum('ij,ij->i', w, direction)
        disc = b * b - (np.einsum('ij,ij->i', w, w) - d * d)
        root = np.sqrt(np.maximum(disc, 0.0))
        best = -np.inf
        for t in (-b - root, -b + root):
            ok = (disc >= 0.0) & (t >= 0.0) & (t <= lengths) & (start_s + t < s_front)
            if ok.any():
                best = max(best, float((start_s + t)[ok].max()))
        if not np.isfinite(best):          # on the straight extension before the start
            w0 = xy[0] - front
            b0 = float(w0 @ direction[0])
            best = -b0 - math.sqrt(b0 * b0 - (float(w0 @ w0) - d * d))
        k = min(max(np.searchsorted(start_s, best, 'right') - 1, 0), len(lengths) - 1)
        front = xy[k] + (best - start_s[k]) * direction[k]
        s_front = best
        out.append(front)
    return np.array(out)


def frame_ratio():
    xy = meander(10000)
    route = Route.from_points(xy)
    s_head = route.length
    _, place = place_function(route, [s_head], LINKS)
    ours = place().positions[:, 0]
    naive = naive_frame(xy, s_head, LINKS)
    error = float(np.abs(ours - naive).max())
    timed = interleaved_best({'ours': place,
                              'naive': lambda: naive_frame(xy, s_head, LINKS)}, 3,
                             {'ours': 10, 'naive': 1})
    t_ours, t_naive = timed['ours'], timed['naive']
    print(f'one frame, 224 handles, 10,000 vertices: ours {t_ours * 1e3:.2f} ms, naive scan '
          f'{t_naive * 1e3:.1f} ms: {t_naive / t_ours:.0f}x (target >= '
          f'{FRAME_RATIO_TARGET:g}x); largest difference {error:.1e} m')
    return t_naive / t_ours >= FRAME_RATIO_TARGET and error < 1e-9


def frame_slope():
    sizes = [1000, 3162, 10000, 31623, 100000]
    costs = []
    for n in sizes:
        route = Route.from_points(meander(n))
        heads = np.linspace(0.5 * route.length, route.length, 8)
        costs.append(best_of(place_function(route, heads, LINKS)[1], 7)[0] / heads.size)
    slope = float(np.polyfit(np.log(sizes), np.log(costs), 1)[0])
    listing = ', '.join(f'{n}: {c * 1e3:.2f} ms' for n, c in zip(sizes, costs))
    print(f'frame cost by vertices ({listing}): log-log slope {slope:.3f} '
          f'(target <= {SLOPE_TARGET:g})')
    return slope <= SLOPE_TARGET


def parade_loop(n=2001):
    """100 m of polyline: one and a bit turns, widening, back across the chain's own body."""
    t = np.linspace(0.0, 1.0, n)
    angle = 2.0 * math.pi * 1.15 * t
    radius = 12.0 + 3.0 * t
    xy = np.stack([radius * np.sin(angle), 12.0 - radius * np.cos(angle)], axis=-1)
    length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    return Route.from_points(xy * (100.0 / length))


def contact_ratio():
    scenario = route_scenario(parade_loop(), 1.0, BenchGeometry())
    event = first_contact_on_route(scenario)
    slow = first_contact_on_route(scenario, use_repeats=False, check=False)
    same = (event is not None and slow is not None and abs(event.time - slow.time) < 1e-9
            and (event.bench_a, event.bench_b) == (slow.bench_a, slow.bench_b))
    timed = interleaved_best({
        'ours': lambda: first_contact_on_route(scenario),
        'all': lambda: first_contact_on_route(scenario, use_repeats=False, check=False)}, 3)
    t_ours, t_all = timed['ours'], timed['all']
    print(f'first contact on a 100 m polyline loop: t = {event.time:.6f} s, benches '
          f'{event.bench_a} and {event.bench_b}; ours {t_ours:.3f} s (followability '
          f'certificate included), all pairs {t_all:.3f} s: {t_all / t_ours:.1f}x (target >= '
          f'{CONTACT_RATIO_TARGET:g}x), same answer: {same}')
    return same and t_all / t_ours >= CONTACT_RATIO_TARGET


def decode_ratio(n=100000):
    from dragon_ros.cdr import decode_path_points
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    from rclpy.serialization import deserialize_message, serialize_message
    xy = meander(n)
    path = Path()
    path.header.frame_id = 'map'
    for x, y in xy.tolist():
        pose = PoseStamped()
        pose.header.frame_id = 'map'
        pose.pose.position.x, pose.pose.position.y = x, y
        path.poses.append(pose)
    data = serialize_message(path)

    def rclpy_points():
        return np.array([(p.pose.position.x, p.pose.position.y)
                         for p in deserialize_message(data, Path).poses])
    same = np.array_equal(decode_path_points(data), rclpy_points())
    t_ours = best_of(lambda: decode_path_points(data), 5)[0]
    t_rclpy = best_of(rclpy_points, 2)[0]
    print(f'a {n:,}-pose nav_msgs/Path to positions: from its bytes {t_ours * 1e3:.1f} ms, '
          f'rclpy {t_rclpy * 1e3:.0f} ms: {t_rclpy / t_ours:.0f}x (target >= '
          f'{DECODE_RATIO_TARGET:g}x), same positions: {same}')
    return same and t_rclpy / t_ours >= DECODE_RATIO_TARGET


def main():
    results = [frame_ratio(), frame_slope(), contact_ratio(), decode_ratio()]
    if not all(results):
        print('MISSED a target')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
