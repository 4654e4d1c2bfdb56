"""
Benchmark of the kinematics core against the common way of computing the contest tables.

Yardsticks, timed in this process in the same run:
* the common way (written here, as contest solutions usually do it): the head's theta from the
  arc length with scipy.optimize.fsolve, then every handle with a scalar fsolve of the chord
  equation in theta, per handle per second; speeds by central differences of those positions in
  time (dt = 1e-4 s, three solves per handle).  Ours: ``Scenario.state`` (global Newton over
  the chain, exact rigid-link speeds).  Same positions and speeds checked;
* the numpy calibrations of ``yardsticks`` (``numpy_bulk`` for the tables, ``numpy_small`` for
  one frame), timed in turn with ours, best of ``ROUNDS`` rounds each.
Targets (exit status 1 on a miss; absolute times printed for information only):
* the 224 x 301 table >= ``TABLE_RATIO_TARGET`` (200) x faster than fsolve (fsolve timed on
  every 10th second and scaled, so that it is timed as often as ours; 262-433x here idle and
  with one core loaded; 242x on the issue's machine as medians): catches the table 30 % slower;
* the 224 x 301 table <= ``TABLE_CALIBRATIONS`` (0.85; measured 0.52-0.63), one frame <=
  ``FRAME_CALIBRATIONS`` (0.19; measured 0.13-0.15), the turnaround table 224 x 201 <=
  ``TURN_CALIBRATIONS`` (1.15; measured 0.81-0.89) calibrations: each catches its workload
  some 30-40 % slower (docs/performance.md: the figures).
Run: make bench, or scripts/ros_env.sh python benchmarks/bench_kinematics.py
"""

import math
import sys
import warnings

from dragon_kinematics.scenarios import coil_in, turnaround
import numpy as np
from scipy.optimize import fsolve
from yardsticks import interleaved_best, numpy_bulk, numpy_small

PITCH = 0.55
THETA0 = 32 * math.pi
DT = 1e-4
ROUNDS = 7
TABLE_RATIO_TARGET = 200.0
TABLE_CALIBRATIONS = 0.85
FRAME_CALIBRATIONS = 0.19
TURN_CALIBRATIONS = 1.15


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


def _ms(seconds):
    return f'{seconds * 1e3:9.3f} ms'


def main():
    # fsolve warns when it cannot improve a root that is already at rounding level
    warnings.filterwarnings('ignore', category=RuntimeWarning)
    scenario = coil_in(pitch=PITCH, theta0=THETA0)
    turn = turnaround()
    links = scenario.geometry.link_lengths()
    times = np.arange(0.0, 301.0)
    window = np.arange(-100.0, 101.0)
    frame = np.array([300.0])
    state = scenario.state(times)                           # warm-up
    turn.state(window)
    timed = interleaved_best({
        'table': lambda: scenario.state(times), 'turnaround': lambda: turn.state(window),
        'frame': lambda: scenario.state(frame), 'bulk': numpy_bulk, 'small': numpy_small},
        ROUNDS, {'table': 3, 'turnaround': 3, 'frame': 30, 'bulk': 2, 'small': 3})
    # fsolve on every 10th second (31 of the 301: the same work per second), scaled to 301, so
    # that its runs are short enough to be timed as often as ours.
    sampled = times[::10]
    base = interleaved_best({'table': lambda: baseline_state(sampled, links),
                             'frame': lambda: baseline_state(frame, links)}, 3, {'table': 1,
                                                                                 'frame': 3})
    base_table, base_one = base['table'] * times.size / sampled.size, base['frame']
    base_pos, base_speed = baseline_state(sampled, links)
    dpos = float(np.max(np.abs(state.positions[:, ::10] - base_pos)))
    dspeed = float(np.max(np.abs(state.speeds[:, ::10] - base_speed)))
    bulk, small = timed['bulk'], timed['small']
    print(f'Best of {ROUNDS} interleaved rounds, CPU time; calibrations: numpy_bulk '
          f'{_ms(bulk).strip()}, numpy_small {_ms(small).strip()}')
    ratio = base_table / timed['table']
    print('coil-in table 224 x 301 (positions + speeds)')
    print(f'  ours     {_ms(timed["table"])} = {timed["table"] / bulk:.3f} bulk calibrations '
          f'(target <= {TABLE_CALIBRATIONS:g})')
    print(f'  fsolve   {_ms(base_table)}: per handle per second, central-difference speeds '
          f'(31 seconds timed, x 301 / 31)')
    print(f'  speed-up {ratio:9.0f} x (target >= {TABLE_RATIO_TARGET:g} x)')
    print(f'  max |position difference| {dpos:.3e} m, max |speed difference| {dspeed:.3e} m/s'
          ' (every 10th second; the fsolve speeds carry its ~1e-8 differencing error)')
    print('one frame (t = 300 s, 224 handles)')
    print(f'  ours     {_ms(timed["frame"])} = {timed["frame"] / small:.3f} small calibrations '
          f'(target <= {FRAME_CALIBRATIONS:g})')
    print(f'  fsolve   {_ms(base_one)}: speed-up {base_one / timed["frame"]:.0f} x')
    print('turnaround window 224 x 201 (positions + speeds)')
    print(f'  ours     {_ms(timed["turnaround"])} = {timed["turnaround"] / bulk:.3f} bulk '
          f'calibrations (target <= {TURN_CALIBRATIONS:g})')
    missed = []
    if ratio < TABLE_RATIO_TARGET:
        missed.append(f'table speed-up {ratio:.0f} x < {TABLE_RATIO_TARGET:g} x')
    if dpos > 1e-9 or dspeed > 1e-6:
        missed.append('positions or speeds differ from the fsolve tables')
    for name, unit, target in (('table', bulk, TABLE_CALIBRATIONS),
                               ('frame', small, FRAME_CALIBRATIONS),
                               ('turnaround', bulk, TURN_CALIBRATIONS)):
        if timed[name] / unit > target:
            missed.append(f'{name} {timed[name] / unit:.3f} > {target:g} calibrations')
    for line in missed:
        print('MISSED: ' + line)
    return 1 if missed else 0


if __name__ == '__main__':
    sys.exit(main())
