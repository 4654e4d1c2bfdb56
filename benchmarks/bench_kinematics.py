"""
Benchmark of the kinematics core against the common way of computing the contest tables.

Baseline (written here, as contest solutions usually do it): the head's theta from the arc
length with scipy.optimize.fsolve, then every handle with a scalar fsolve of the chord equation
in theta, per handle per second; speeds by central differences of those positions in time
(dt = 1e-4 s, three solves per handle). Ours: ``Scenario.state`` (global Newton over the chain,
exact rigid-link speeds). Prints median times over repeated runs, the speed-up and the largest
position / speed differences. Run:
PYTHONPATH=src/dragon_kinematics .venv/bin/python benchmarks/bench_kinematics.py
"""

import math
import statistics
import sys
import time
import warnings

from dragon_kinematics.scenarios import coil_in, turnaround
import numpy as np
from scipy.optimize import fsolve

PITCH = 0.55
THETA0 = 32 * math.pi
DT = 1e-4
TABLE_RATIO_TARGET = 200.0


def baseline_positions(times, links, pitch=PITCH, theta0=THETA0):
    """Return positions (H, T, 2) from scalar fsolve calls, handle by handle, second by second."""
    b = pitch / (2 * math.pi)

    def length(t):
        return 0.5 * b * (t * math.sqrt(1 + t * t) + math.asinh(t))

    l0 = length(theta0)
    out = np.empty((links.size + 1, len(times), 2))
    for j, t in enumerate(times):
        theta = fsolve(lambda x: length(x[0]) - (l0 - t), [theta0], xtol=1e-12)[0]
        for k in range(links.size + 1):
            x0, y0 = b * theta * math.cos(theta), b * theta * math.sin(theta)
            out[k, j] = x0, y0
            if k == links.size:
                break
            d = links[k]

            def chord(x):
                return ((b * x[0] * math.cos(x[0]) - x0) ** 2
                        + (b * x[0] * math.sin(x[0]) - y0) ** 2 - d * d)

            theta = fsolve(chord, [theta + d / (b * theta)], xtol=1e-12)[0]
    return out


def baseline_state(times, links):
    """Return (positions (H, T, 2), speeds (H, T)) the baseline way."""
    times = np.asarray(times, dtype=float)
    pos = baseline_positions(times, links)
    ahead = baseline_positions(times + DT, links)
    behind = baseline_positions(times - DT, links)
    speeds = np.linalg.norm((ahead - behind) / (2 * DT), axis=-1)
    return pos, speeds


def median_time(func, repeat):
    """Return (median wall time, median CPU time of this process) in seconds over runs."""
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        func()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def _ms(seconds):
    return f'{seconds * 1e3:9.3f} ms'


def main():
    # fsolve warns when it cannot improve a root that is already at rounding level
    warnings.filterwarnings('ignore', category=RuntimeWarning)
    scenario = coil_in(pitch=PITCH, theta0=THETA0)
    links = scenario.geometry.link_lengths()
    times = np.arange(0.0, 301.0)
    frame = np.array([300.0])

    scenario.state(times)                                   # warm-up
    table = median_time(lambda: scenario.state(times), 31)
    one = median_time(lambda: scenario.state(frame), 301)
    state = scenario.state(times)
    base_table = median_time(lambda: baseline_state(times, links), 2)
    base_one = median_time(lambda: baseline_state(frame, links), 7)
    base_pos, base_speed = baseline_state(times[::10], links)

    dpos = float(np.max(np.abs(state.positions[:, ::10] - base_pos)))
    dspeed = float(np.max(np.abs(state.speeds[:, ::10] - base_speed)))
    print('Medians of repeated runs; wall clock (CPU time of this process, which is what counts')
    print('when other jobs share the cores).')
    print('coil-in table 224 x 301 (positions + speeds), targets <= 20 ms and >= 200 x')
    print(f'  ours     {_ms(table[0])} ({_ms(table[1]).strip()} CPU)')
    print(f'  baseline {_ms(base_table[0])} ({_ms(base_table[1]).strip()} CPU): fsolve per'
          ' handle per second, central-difference speeds')
    print(f'  speed-up {base_table[0] / table[0]:9.0f} x   ({base_table[1] / table[1]:.0f} x CPU)')
    print(f'  max |position difference| {dpos:.3e} m, max |speed difference| {dspeed:.3e} m/s'
          ' (every 10th second; the baseline speeds carry its ~1e-8 differencing error)')
    print('one frame (t = 300 s, 224 handles), target <= 0.5 ms')
    print(f'  ours     {_ms(one[0])} ({_ms(one[1]).strip()} CPU)')
    print(f'  baseline {_ms(base_one[0])} ({_ms(base_one[1]).strip()} CPU)')
    print(f'  speed-up {base_one[0] / one[0]:9.0f} x   ({base_one[1] / one[1]:.0f} x CPU)')

    turn = turnaround()
    window = np.arange(-100.0, 101.0)
    turn.state(window)
    turn_table = median_time(lambda: turn.state(window), 31)
    turn_one = median_time(lambda: turn.state(np.array([12.0])), 201)
    print('turnaround window 224 x 201 (positions + speeds)')
    print(f'  ours     {_ms(turn_table[0])} ({_ms(turn_table[1]).strip()} CPU)')
    print(f'  one frame (t = 12 s, handles on all four segments) {_ms(turn_one[0]).strip()}'
          f' ({_ms(turn_one[1]).strip()} CPU)')
    # The ratio target fails the run; absolute times depend on the machine and are printed only.
    ratio = base_table[1] / table[1]
    if ratio < TABLE_RATIO_TARGET:
        print(f'MISSED: table speed-up {ratio:.0f} x CPU < {TABLE_RATIO_TARGET:g} x')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
