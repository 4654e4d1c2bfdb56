"""
Collision benchmark: one frame through broad + narrow phase, and the coil-in limit end to end.

Run: PYTHONPATH=src/dragon_kinematics:src/dragon_collision .venv/bin/python
benchmarks/bench_collision.py

Baselines, in the same process, on the same real 223-bench frames near the coil-in limit:
a naive all-pairs SAT loop in pure Python (per pair, no numpy), and shapely's vectorised GEOS
path (``shapely.polygons``, ``STRtree.query(predicate='intersects')`` for the contacts,
``shapely.distance`` on the same candidate pairs as ours for the least clearance).  Targets
(issue #23): the slowest of those frames <= 0.25 ms, >= 8x faster than shapely and >= 50x
faster than the naive loop, with the same contacts, depths and least clearance; exit code 1
on a miss.  Each time is the best of many repeats, so a shared machine's load spikes do not
count.  Also printed: the slowest frame of the coil-in 0..412.5 s and the turnaround
-100..100 s, and the coil-in limit end to end (<= 0.2 s; timed against the all-pairs search
without the repeat reduction of ``contact_search``).
"""

import math
import sys
import time

from dragon_collision.broad_phase import candidate_pairs
from dragon_collision.contact_search import coil_in_limit, earliest_contact, min_clearance_over
from dragon_collision.frame_check import check_frame
from dragon_collision.rectangles import bench_rectangles
from dragon_kinematics.scenarios import coil_in, turnaround
import numpy as np
import shapely

FRAME_RATIO_TARGET = 50.0
SHAPELY_RATIO_TARGET = 8.0
FRAME_MS_TARGET = 0.25
# The first reach of frame_check's least-clearance search (m): shapely's distances are taken
# over the same candidate pairs.
REACH = 0.3


def naive_contacts(positions, geometry):
    """All-pairs separating-axis test, one pair at a time in plain Python: overlapping pairs."""
    pts = [(float(x), float(y)) for x, y in positions]
    lengths = [float(v) for v in geometry.bench_lengths()]
    half_w = 0.5 * geometry.width
    rects = []
    for k in range(len(pts) - 1):
        (x0, y0), (x1, y1) = pts[k], pts[k + 1]
        span = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / span, (y1 - y0) / span
        vx, vy = -uy, ux
        cx, cy, hl = 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * lengths[k]
        corners = [(cx + su * hl * ux + sv * half_w * vx, cy + su * hl * uy + sv * half_w * vy)
                   for su, sv in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        rects.append((corners, ((ux, uy), (vx, vy))))
    found = []
    for a in range(len(rects)):
        for b in range(a + 2, len(rects)):
            ca, axes_a = rects[a]
            cb, axes_b = rects[b]
            depth = math.inf
            for ax, ay in axes_a + axes_b:
                pa = [x * ax + y * ay for x, y in ca]
                pb = [x * ax + y * ay for x, y in cb]
                overlap = min(max(pa), max(pb)) - max(min(pa), min(pb))
                if overlap <= 0.0:
                    break
                depth = min(depth, overlap)
            else:
                found.append((a, b, depth))
    return found


def shapely_frame(positions, geometry, first, second):
    """
    Shapely's vectorised path on one frame: (contact pairs, least distance m).

    The bench polygons from the same corners, contacts by an STR-tree query (non-adjacent
    intersecting pairs), the least distance over the candidate pairs (first, second).
    """
    polygons = shapely.polygons(bench_rectangles(positions, geometry).corners())
    a, b = shapely.STRtree(polygons).query(polygons, predicate='intersects')
    keep = b >= a + 2
    least = float(shapely.distance(polygons[first], polygons[second]).min())
    return sorted(zip(a[keep].tolist(), b[keep].tolist())), least


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def bench_frames(scenario, frame_times):
    """Time ours, shapely's and the naive loop on each frame; return (ours s, ratios, same)."""
    geometry = scenario.geometry
    frames = np.moveaxis(scenario.state(frame_times).positions, 0, -2)
    print(f'{"t (s)":>8} {"contacts":>8} {"pairs":>6} {"ours (ms)":>10} {"shapely (ms)":>13} '
          f'{"ratio":>6} {"naive (ms)":>11} {"ratio":>6}  same')
    ours, to_shapely, to_naive, same_all = [], [], [], True
    for t, positions in zip(frame_times, frames):
        rects = bench_rectangles(positions, geometry)
        first, second = candidate_pairs(rects.center, rects.radius, REACH)
        fast, check = best_of(lambda: check_frame(positions, geometry), 300)
        yard, (touching, least) = best_of(
            lambda: shapely_frame(positions, geometry, first, second), 30)
        slow, naive = best_of(lambda: naive_contacts(positions, geometry), 3)
        pairs = list(zip(check.bench_a.tolist(), check.bench_b.tolist()))
        same = ([(a, b) for a, b, _ in naive] == pairs == touching
                and np.allclose([d for _, _, d in naive], check.depth, rtol=0.0, atol=1e-12)
                and abs(max(check.min_clearance, 0.0) - least) <= 1e-9)
        ours.append(fast)
        to_shapely.append(yard / fast)
        to_naive.append(slow / fast)
        same_all = same_all and same
        print(f'{t:8.1f} {len(check.bench_a):8d} {check.pairs_checked:6d} {fast * 1e3:10.3f} '
              f'{yard * 1e3:13.3f} {yard / fast:6.1f} {slow * 1e3:11.1f} {slow / fast:6.0f}  '
              f'{same}')
    return ours, to_shapely, to_naive, same_all


def slowest_frame_ms(scenario, frame_times, repeat=30):
    """Return (slowest best-of-``repeat`` check_frame time over the frames in ms, its time)."""
    positions = np.moveaxis(scenario.state(frame_times).positions, 0, -2)
    times = [best_of(lambda: check_frame(p, scenario.geometry), repeat)[0] for p in positions]
    k = int(np.argmax(times))
    return times[k] * 1e3, float(frame_times[k])


def frame_targets():
    """Print the frame-check table and the targets; return the list of targets missed."""
    scenario = coil_in()
    print('Frame check, 223 benches, real coil-in frames near the limit')
    ours, to_shapely, to_naive, same = bench_frames(
        scenario, np.array([411.0, 412.0, 412.5, 413.0, 415.0]))
    slowest = max(ours) * 1e3
    print(f'slowest frame {slowest:.3f} ms (target <= {FRAME_MS_TARGET:g} ms); worst ratio to '
          f'shapely {min(to_shapely):.1f}x (target >= {SHAPELY_RATIO_TARGET:g}x), to the '
          f'naive loop {min(to_naive):.0f}x (target >= {FRAME_RATIO_TARGET:g}x); same '
          f'contacts, depths and least clearance: {same}')
    for name, scene, times in (('coil-in 0..412.5 s', scenario, np.linspace(0.0, 412.5, 34)),
                               ('turnaround -100..100 s', turnaround(),
                                np.linspace(-100.0, 100.0, 21))):
        ms, at = slowest_frame_ms(scene, times)
        print(f'slowest frame of the {name}: {ms:.3f} ms at t = {at:.1f} s (printed only)')
    missed = []
    if slowest > FRAME_MS_TARGET:
        missed.append(f'frame check {slowest:.3f} ms > {FRAME_MS_TARGET:g} ms')
    if min(to_shapely) < SHAPELY_RATIO_TARGET:
        missed.append(f'frame check {min(to_shapely):.1f}x < {SHAPELY_RATIO_TARGET:g}x shapely')
    if min(to_naive) < FRAME_RATIO_TARGET:
        missed.append(f'frame check {min(to_naive):.0f}x < {FRAME_RATIO_TARGET:g}x the naive loop')
    if not same:
        missed.append('frame check: contacts, depths or least clearance differ')
    return missed


def main():
    missed = frame_targets()
    scenario = coil_in()
    print('\nCoil-in limit (pitch 0.55 m, 1 m/s), end to end')
    cpu = time.process_time()
    elapsed, limit = best_of(coil_in_limit, 3)
    cpu = (time.process_time() - cpu) / 3
    print(f'time {limit.time:.9f} s, benches {limit.bench_a} and {limit.bench_b}, '
          f'd clearance/dt {limit.clearance_rate:.6f} m/s')
    print(f'search {elapsed:.3f} s wall best of 3, {cpu:.3f} s CPU mean (target <= 0.2 s), '
          f'frames evaluated {limit.event.frames_evaluated}')
    # The same certified search over every pair for the whole window (no repeat reduction).
    t_end = (scenario.route.s_max - scenario.s_head0) / scenario.head_speed
    cpu = time.process_time()
    all_elapsed, full = best_of(lambda: earliest_contact(scenario, 0.0, t_end,
                                                         use_repeats=False), 3)
    all_cpu = (time.process_time() - cpu) / 3
    print(f'all pairs over the whole window: {all_elapsed:.3f} s wall, {all_cpu:.3f} s CPU, '
          f'same contact: {(full.bench_a, full.bench_b) == (limit.bench_a, limit.bench_b)} '
          f'(|dt| {abs(full.time - limit.time):.1e} s); reduction {all_elapsed / elapsed:.1f}x')
    start = time.perf_counter()
    state = limit.state
    print(f'ChainState at the limit: {time.perf_counter() - start:.3f} s more '
          f'(head at {state.positions[0, 0, 0]:.6f}, {state.positions[0, 0, 1]:.6f} m)')

    print('\nOther searches')
    elapsed, least = best_of(lambda: min_clearance_over(scenario, 400.0, 412.0), 1)
    print(f'coil-in least clearance over [400, 412] s: {least.value * 1e3:.4f} mm at '
          f't = {least.time:.4f} s, benches {least.bench_a}, {least.bench_b} ({elapsed:.3f} s)')
    turn = turnaround()
    elapsed, event = best_of(lambda: earliest_contact(turn, -100.0, 100.0), 1)
    print(f'turnaround (pitch 1.7 m) earliest contact in [-100, 100] s: {event} '
          f'({elapsed:.3f} s)')
    for line in missed:
        print('MISSED: ' + line)
    return 1 if missed else 0


if __name__ == '__main__':
    sys.exit(main())
