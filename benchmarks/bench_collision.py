"""
Collision benchmark: one frame through broad + narrow phase, and the coil-in limit end to end.

Run: PYTHONPATH=src/dragon_kinematics:src/dragon_collision .venv/bin/python
benchmarks/bench_collision.py

Baseline, in the same process: a naive all-pairs SAT loop in pure Python (per pair, no numpy)
on the same real 223-bench frames near the coil-in limit.  Targets: >= 50x faster and <= 1 ms
per frame; coil-in limit end to end <= 0.2 s (also timed against the all-pairs search without
the repeat reduction of ``contact_search``).
"""

import math
import sys
import time

from dragon_collision.contact_search import coil_in_limit, earliest_contact, min_clearance_over
from dragon_collision.frame_check import check_frame
from dragon_kinematics.scenarios import coil_in, turnaround
import numpy as np

FRAME_RATIO_TARGET = 50.0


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


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def main():
    scenario = coil_in()
    geometry = scenario.geometry
    frame_times = np.array([411.0, 412.0, 412.5, 413.0, 415.0])
    frames = np.moveaxis(scenario.state(frame_times).positions, 0, -2)
    print('Frame check, 223 benches, real coil-in frames near the limit')
    print(f'{"t (s)":>8} {"contacts":>8} {"pairs":>6} {"broad+SAT (ms)":>15} '
          f'{"naive (ms)":>11} {"ratio":>7}  same')
    ratios, fast_ms = [], []
    for t, positions in zip(frame_times, frames):
        fast, check = best_of(lambda: check_frame(positions, geometry), 20)
        slow, naive = best_of(lambda: naive_contacts(positions, geometry), 3)
        same = ([(a, b) for a, b, _ in naive] == list(zip(check.bench_a.tolist(),
                                                          check.bench_b.tolist()))
                and np.allclose([d for _, _, d in naive], check.depth))
        ratios.append(slow / fast)
        fast_ms.append(fast * 1e3)
        print(f'{t:8.1f} {len(check.bench_a):8d} {check.pairs_checked:6d} {fast * 1e3:15.3f} '
              f'{slow * 1e3:11.1f} {slow / fast:7.0f}  {same}')
    print(f'worst ratio {min(ratios):.0f}x (target >= 50x), slowest frame {max(fast_ms):.3f} ms '
          '(target <= 1 ms)')

    print('\nCoil-in limit (pitch 0.55 m, 1 m/s), end to end')
    cpu = time.process_time()
    elapsed, limit = best_of(coil_in_limit, 3)
    cpu = (time.process_time() - cpu) / 3
    print(f'time {limit.time:.9f} s, benches {limit.bench_a} and {limit.bench_b}, '
          f'd clearance/dt {limit.clearance_rate:.6f} m/s')
    print(f'search {elapsed:.3f} s wall best of 3, {cpu:.3f} s CPU mean (target <= 0.2 s), '
          f'frames evaluated {limit.event.frames_evaluated}')
    # The same certified search over every pair for the whole window (no repeat reduction).
    t_end = scenario.path.s_max / scenario.head_speed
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
    # Ratio targets fail the run; absolute times depend on the machine and are printed only.
    if min(ratios) < FRAME_RATIO_TARGET:
        print(f'MISSED: frame check {min(ratios):.0f}x < {FRAME_RATIO_TARGET:g}x the naive loop')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
