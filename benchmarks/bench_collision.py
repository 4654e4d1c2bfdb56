"""
Collision benchmark: one frame through broad + narrow phase, and the coil-in limit end to end.

Run: make bench, or scripts/ros_env.sh python benchmarks/bench_collision.py

Yardsticks, in the same process, on the same real 223-bench frames near the coil-in limit: a
naive all-pairs SAT loop in pure Python (per pair, no numpy), and shapely's vectorised GEOS path
(``shapely.polygons``, ``STRtree.query(predicate='intersects')`` for the contacts,
``shapely.distance`` on the same candidate pairs as ours for the least clearance).  Each time is
the best of many repeats in CPU time, ours and the yardstick's interleaved (``yardsticks``), so
a shared machine's load does not count.  Targets (exit code 1 on a miss):

* every frame >= ``SHAPELY_RATIO_TARGET`` (10) x faster than shapely, >= ``FRAME_RATIO_TARGET``
  (50) x faster than the naive loop, with the same contacts, depths and least clearance.  The
  ratio to shapely was 12.5x on the slowest machine seen (2x slower than the issue's), 11.8-13.5x
  on the issue's, 15-19x here (docs/performance.md); 10x catches a frame check 25 % slower
  there, 45 % slower here (the issue's old absolute 0.25 ms is printed only);
* the coil-in limit end to end >= ``LIMIT_RATIO_TARGET`` (3) x faster than the same certified
  search over every pair (no repeat reduction; 4.8x at the issue, 7-8x here): catches the
  repeat reduction lost or made half as effective; and <= ``LIMIT_CALIBRATIONS`` (65) numpy
  calibrations (``yardsticks.numpy_small``, as long as the search, in turn with it): 44-50
  here idle and with one core loaded, so it catches the search 30-50 % slower.
Also printed: the slowest frame of the coil-in 0..412.5 s and of the turnaround -100..100 s.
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
from yardsticks import best_of, interleaved_best, numpy_small

FRAME_RATIO_TARGET = 50.0
SHAPELY_RATIO_TARGET = 10.0
LIMIT_RATIO_TARGET = 3.0
LIMIT_CALIBRATIONS = 65.0
# The absolute goal for the slowest frame (ms): printed, not judged.
FRAME_MS_GOAL = 0.25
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
        check = check_frame(positions, geometry)
        touching, least = shapely_frame(positions, geometry, first, second)
        timed = interleaved_best({
            'ours': lambda: check_frame(positions, geometry),
            'shapely': lambda: shapely_frame(positions, geometry, first, second)},
            10, {'ours': 30, 'shapely': 3})
        fast, yard = timed['ours'], timed['shapely']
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
    print(f"slowest frame {slowest:.3f} ms (printed only; the issue's goal {FRAME_MS_GOAL:g} "
          f'ms); worst ratio to shapely {min(to_shapely):.1f}x (target >= '
          f'{SHAPELY_RATIO_TARGET:g}x), to the naive loop {min(to_naive):.0f}x (target >= '
          f'{FRAME_RATIO_TARGET:g}x); same contacts, depths and least clearance: {same}')
    for name, scene, times in (('coil-in 0..412.5 s', scenario, np.linspace(0.0, 412.5, 34)),
                               ('turnaround -100..100 s', turnaround(),
                                np.linspace(-100.0, 100.0, 21))):
        ms, at = slowest_frame_ms(scene, times)
        print(f'slowest frame of the {name}: {ms:.3f} ms at t = {at:.1f} s (printed only)')
    missed = []
    if min(to_shapely) < SHAPELY_RATIO_TARGET:
        missed.append(f'frame check {min(to_shapely):.1f}x < {SHAPELY_RATIO_TARGET:g}x shapely')
    if min(to_naive) < FRAME_RATIO_TARGET:
        missed.append(f'frame check {min(to_naive):.0f}x < {FRAME_RATIO_TARGET:g}x the naive loop')
    if not same:
        missed.append('frame check: contacts, depths or least clearance differ')
    return missed


def limit_targets(scenario):
    """Print the coil-in limit against its yardsticks; return the list of targets missed."""
    print('\nCoil-in limit (pitch 0.55 m, 1 m/s), end to end')
    limit = coil_in_limit()
    print(f'time {limit.time:.9f} s, benches {limit.bench_a} and {limit.bench_b}, '
          f'd clearance/dt {limit.clearance_rate:.6f} m/s, frames evaluated '
          f'{limit.event.frames_evaluated}')
    # The same certified search over every pair for the whole window (no repeat reduction).
    t_end = (scenario.route.s_max - scenario.s_head0) / scenario.head_speed

    def all_pairs():
        return earliest_contact(scenario, 0.0, t_end, use_repeats=False)
    full = all_pairs()
    same = (full.bench_a, full.bench_b) == (limit.bench_a, limit.bench_b)
    units = 50      # about as long as the search: a load burst as likely to hit either
    timed = interleaved_best({'ours': coil_in_limit, 'all pairs': all_pairs,
                              'calibration': lambda: numpy_small(units)}, 4)
    reduction = timed['all pairs'] / timed['ours']
    calibrations = timed['ours'] * units / timed['calibration']
    print(f'search {timed["ours"]:.3f} s (best of 4; printed only), all pairs over the whole '
          f'window {timed["all pairs"]:.3f} s, same contact: {same} (|dt| '
          f'{abs(full.time - limit.time):.1e} s): {reduction:.1f}x (target >= '
          f'{LIMIT_RATIO_TARGET:g}x); {calibrations:.1f} numpy calibrations of '
          f'{timed["calibration"] / units * 1e3:.2f} ms (target <= {LIMIT_CALIBRATIONS:g})')
    start = time.perf_counter()
    state = limit.state
    print(f'ChainState at the limit: {time.perf_counter() - start:.3f} s more '
          f'(head at {state.positions[0, 0, 0]:.6f}, {state.positions[0, 0, 1]:.6f} m)')
    missed = []
    if reduction < LIMIT_RATIO_TARGET or not same:
        missed.append(f'coil-in limit {reduction:.1f}x < {LIMIT_RATIO_TARGET:g}x the all-pairs '
                      f'search, or another contact')
    if calibrations > LIMIT_CALIBRATIONS:
        missed.append(f'coil-in limit {calibrations:.1f} > {LIMIT_CALIBRATIONS:g} calibrations')
    return missed


def main():
    missed = frame_targets()
    scenario = coil_in()
    missed += limit_targets(scenario)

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
