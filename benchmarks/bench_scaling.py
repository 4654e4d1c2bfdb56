"""
How the cost grows with the dragon: 223, 446, 892 and 1784 benches.

Same bench sizes, the same 0.55 m spiral and the same start (head front handle at theta =
32 pi, 1 m/s inward); a longer dragon only has its tail farther out on the spiral.  For each
length: one frame's placement (``Scenario.state`` at t = 300 s: positions and speeds of every
handle), one frame's collision check (``check_frame`` on that frame), and the coil-in limit end
to end (``coil_in_limit``).  Times are the best of several runs (the machine is shared); the
log-log slope of time against the number of benches is fitted over the four lengths (CPU
times of this process, ``yardsticks``: a shared core's time slices do not count; the frames of
all four lengths timed in the same interleaved rounds, so that the machine's speed of the
moment bends no slope: timed one length after the other, an outlier at load 24 gave the frame
check 1.23).
Targets: placement and frame check slope <= 1.2 (linear to n log n).  The coil-in limit's
slope is printed, not bounded (README: its growth).  Exit code 1 when a target is missed.  Run:
scripts/ros_env.sh python benchmarks/bench_scaling.py
"""

import sys

from dragon_collision.contact_search import coil_in_limit
from dragon_collision.frame_check import check_frame
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in
import numpy as np
from yardsticks import best_of, interleaved_best

SIZES = (223, 446, 892, 1784)
SLOPE_TARGET = 1.2
FRAME_TIME_S = 300.0


def slope(sizes, seconds):
    """Least-squares slope of log(seconds) against log(sizes)."""
    return float(np.polyfit(np.log(sizes), np.log(seconds), 1)[0])


def main():
    rows = {'placement': [], 'frame check': [], 'coil-in limit': []}
    calls, limits = {}, {}
    for n in SIZES:
        geometry = BenchGeometry(n_benches=n)
        scenario = coil_in(geometry=geometry)
        times = np.array([FRAME_TIME_S])
        positions = scenario.state(times).positions[:, 0, :]     # warm-up: path tables, imports
        check_frame(positions, geometry)
        calls[('placement', n)] = lambda scenario=scenario, times=times: scenario.state(times)
        calls[('frame check', n)] = (lambda positions=positions, geometry=geometry:
                                     check_frame(positions, geometry))
        limits[n] = best_of(lambda geometry=geometry: coil_in_limit(geometry=geometry), 2)
    # The frame times of all lengths in the same rounds: a slower stretch of a shared machine
    # then costs every length alike instead of bending the slope.
    best = interleaved_best(calls, 8, 3)
    print(f'{"benches":>8} {"placement (ms)":>15} {"frame check (ms)":>17} '
          f'{"coil-in limit (s)":>18}  first contact')
    for n in SIZES:
        limit_s, limit = limits[n]
        rows['placement'].append(best[('placement', n)])
        rows['frame check'].append(best[('frame check', n)])
        rows['coil-in limit'].append(limit_s)
        print(f'{n:8d} {rows["placement"][-1] * 1e3:15.3f} {rows["frame check"][-1] * 1e3:17.3f} '
              f'{limit_s:18.3f}  {limit.time:.6f} s, benches {limit.bench_a} and '
              f'{limit.bench_b}')
    missed = []
    for name, seconds in rows.items():
        value = slope(SIZES, seconds)
        bounded = name != 'coil-in limit'
        target = f' (target <= {SLOPE_TARGET:g})' if bounded else ' (no target; see README)'
        print(f'log-log slope, {name}: {value:.2f}{target}')
        if bounded and value > SLOPE_TARGET:
            missed.append(name)
    if missed:
        print('MISSED: ' + ', '.join(missed))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
