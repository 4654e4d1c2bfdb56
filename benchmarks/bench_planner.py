"""
Planner benchmark: line searches, the turnaround GA, head speed and the default calls.

Run: make bench, or scripts/ros_env.sh python benchmarks/bench_planner.py [--quick] [--full]

1. Minimal pitch to 1e-6 m with the Illinois root finder on the signed least clearance (the
   default), the paper's improved golden section, the plain golden section and bisection on
   the real feasibility predicate (each evaluation a certified coil-in): evaluations, time,
   answer.  Target: Illinois >= 3x faster than the improved golden section, same answer to
   1e-6 m (exit code 1 when missed).
2. The shortest S-curve with the entry radius free, on a box where the optimum is known in
   closed form (entry radius in [3.5, 4.5] m, ratio 1: every design is feasible there, so the
   optimum is the bound's length): the paper's GA (``method='ga'``, today's settings:
   population 6, up to 40 generations), timed until its best is within 1e-4 m, is the
   baseline of the bound method (``method='bound'``, the default: one evaluation at the lower
   entry bound proves the optimum, turnaround_search's docstring).  Target (issue #23): the bound
   method within 1e-4 m of the optimum in <= 1/3 of the GA's time of the same run.
   --full adds ratio 2, entry in [4.0, 4.5] m, where chain continuity sets the optimum
   (the bound method's bisection vs the GA).
3. The default calls against the numpy calibration of ``yardsticks`` (``numpy_small``, in
   units as long as the call, timed in turn with it, best of each in CPU time):
   search_pitch() <= ``PITCH_CALIBRATIONS`` (270; measured 126-210 here, idle and with one core
   loaded) and max_head_speed() <= ``SPEED_CALIBRATIONS`` (75; measured 45-53): each catches
   its search some 30-40 % slower.  The issue's absolute goals (2 s, 0.5 s, 50 ms for the
   turnaround states, judged in bench_kinematics.py) and plan_turnaround() are printed only.
Times are CPU times of this process (``yardsticks``: another process's time slices of a shared
core do not count).  --quick skips the golden and bisection pitch runs.
"""

import statistics
import sys
import time

from dragon_kinematics.scenarios import turnaround
from dragon_kinematics.turnaround_shape import TurnaroundShape
from dragon_planner import pitch_search
from dragon_planner.genetic import GAConfig
from dragon_planner.head_speed import max_head_speed
from dragon_planner.turnaround_bound import smallest_entry_radius
from dragon_planner.turnaround_design import s_curve_length
from dragon_planner.turnaround_search import plan_turnaround
from dragon_planner.turnaround_verdict import design_feasible
import numpy as np
from yardsticks import interleaved_best, numpy_small

ROOT_RATIO_TARGET = 3.0
#: Interleaved rounds of the two pitch searches and their calibration, best of each: with 3
#: the ratio came out 2.93 once (3.4-4.2 in the other runs), this machine's core speed moving
#: by half from one second to the next.
PITCH_ROUNDS = 5
BOUND_RATIO_TARGET = 3.0
# Numpy calibrations (yardsticks.numpy_small) timed beside the searches, in units as long as a
# pitch search, so that a load burst is as likely to hit either.
CALIBRATION_UNITS = 150
PITCH_CALIBRATIONS = 270.0
SPEED_CALIBRATIONS = 75.0


def timed(fn, *args, **kwargs):
    start = time.perf_counter()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - start


class _CostLog:
    """Wrap the pitch_feasibility search_pitch calls (pitch_search's name) to split by verdict."""

    def __init__(self):
        self.inner = pitch_search.pitch_feasibility
        self.rows = []

    def __call__(self, *args, **kwargs):
        start = time.perf_counter()
        result = self.inner(*args, **kwargs)
        self.rows.append((result.feasible, time.perf_counter() - start))
        return result

    def split(self):
        feasible = [t for ok, t in self.rows if ok]
        infeasible = [t for ok, t in self.rows if not ok]
        return len(feasible), sum(feasible), len(infeasible), sum(infeasible)


def bench_line_searches(quick):
    print('== minimal pitch, tolerance 1e-6 m, bracket [0.30, 0.55] m')
    methods = (('illinois', 'improved_golden') if quick
               else ('illinois', 'improved_golden', 'golden', 'bisection'))
    # Warm-up: one whole search, so that every lazily imported module (scipy's k-d tree, loaded
    # on first use since the start-up work of issue 23) and cache is in before the timing.
    pitch_search.search_pitch(method='illinois')
    log = _CostLog()
    pitch_search.pitch_feasibility = log            # search_pitch looks it up at call time
    runs = {}
    try:
        for method in methods:
            log.rows.clear()
            result, seconds = timed(pitch_search.search_pitch, method=method)
            runs[method] = (result, seconds)
            n_ok, t_ok, n_bad, t_bad = log.split()
            print(f'{method:>16}: pitch {result.pitch:.9f} m  width '
                  f'{result.upper - result.lower:.2e}  iterations {result.iterations:3d}  '
                  f'evaluations {result.evaluations:3d} ({n_ok} feasible {t_ok:.2f} s, '
                  f'{n_bad} infeasible {t_bad:.2f} s)  {seconds:6.2f} s')
    finally:
        pitch_search.pitch_feasibility = log.inner
    if 'bisection' in runs:
        base_eval, base_time = runs['bisection'][0].evaluations, runs['bisection'][1]
        for method, (result, seconds) in runs.items():
            print(f'{method:>16}: evaluations x{result.evaluations / base_eval:.2f}, '
                  f'time x{seconds / base_time:.2f} of bisection (times vary with the load)')
    end_only, seconds = timed(pitch_search.search_pitch, method='bisection', check='end_only')
    whole = runs['illinois'][0].pitch
    print(f'{"end-only check":>16}: pitch {end_only.pitch:.9f} m ({seconds:.2f} s), '
          f'{whole - end_only.pitch:.6f} m below the whole-path answer')
    root, golden = runs['illinois'][0], runs['improved_golden'][0]
    # The ratio and the calibrations from interleaved rounds (best of each): one run of each
    # above is at the mercy of a load burst.
    best = interleaved_best({
        'illinois': pitch_search.search_pitch,
        'improved_golden': lambda: pitch_search.search_pitch(method='improved_golden'),
        'calibration': lambda: numpy_small(CALIBRATION_UNITS)}, PITCH_ROUNDS)
    calibration = best['calibration'] / CALIBRATION_UNITS
    ratio = best['improved_golden'] / best['illinois']
    same = abs(root.pitch - golden.pitch) <= 1e-6
    print(f'illinois vs improved golden (best of {PITCH_ROUNDS} interleaved): {ratio:.2f}x faster '
          f'(target >= '
          f'{ROOT_RATIO_TARGET:g}x), {root.evaluations} vs {golden.evaluations} evaluations, '
          f'same answer to 1e-6 m: {same}')
    return best['illinois'], calibration, ratio >= ROOT_RATIO_TARGET and same


def bench_ga_vs_optimum():
    """Time the paper's GA to within 1e-4 m of the known optimum, then the bound method."""
    print('== shortest S-curve, entry in [3.5, 4.5] m, ratio 1: the GA vs the bound method')
    bound = 3.5
    optimum = s_curve_length(1.7, bound)
    assert design_feasible(1.7, TurnaroundShape(bound, (1.0,))), \
        'the bound design should be feasible'
    reached = {}
    start = time.perf_counter()

    def on_generation(generation, length, fitness):
        if 'generation' not in reached and length - optimum <= 1e-4:
            reached.update(generation=generation, seconds=time.perf_counter() - start)

    config = GAConfig(population=6, generations=40, elite=2, patience=40, mutation_decay=0.8)
    box = {'radius_ratio': 1.0, 'entry_bounds': (bound, 4.5), 'ratio_bounds': (1.0, 1.0),
           'verify': False}
    plan, seconds = timed(plan_turnaround, config=config, on_generation=on_generation,
                          should_stop=lambda: 'generation' in reached, method='ga', **box)
    print(f'closed-form optimum {optimum:.6f} m at r_e = {bound} m; GA best '
          f'{plan.total_length:.6f} m at r_e = {plan.entry_radius:.6f} m '
          f'after {plan.generations} generations, {plan.evaluations} designs, {seconds:.1f} s')
    if reached:
        ga_seconds = reached['seconds']
        print(f'GA within 1e-4 m of the optimum at generation {reached["generation"]} '
              f'({ga_seconds:.2f} s)')
    else:
        ga_seconds = seconds
        print(f'GA did not come within 1e-4 m of the optimum within the generation cap '
              f'({seconds:.2f} s taken as its time)')
    exact, exact_seconds = timed(plan_turnaround, config=config, method='bound', **box)
    ratio = ga_seconds / exact_seconds
    close = exact.total_length - optimum <= 1e-4
    print(f'bound method: {exact.total_length:.6f} m at r_e = {exact.entry_radius:.6f} m, '
          f'proven optimal {exact.proven_optimal}, {exact.evaluations} designs, '
          f'{exact_seconds:.2f} s: {ratio:.1f}x faster than the GA (target >= '
          f'{BOUND_RATIO_TARGET:g}x), within 1e-4 m: {close}')
    return ratio >= BOUND_RATIO_TARGET and close


def bench_boundary_limited():
    """--full only: ratio 2, where chain continuity limits the entry radius (a minute or more)."""
    print('== --full: boundary-limited optimum, ratio 2, entry in [4.0, 4.5] m')
    det, seconds = timed(smallest_entry_radius, 1.7, 2.0, 4.0, 4.5, 1e-5)
    optimum = s_curve_length(1.7, det.upper)
    print(f'bisection: r_e = {det.upper:.6f} m, length {optimum:.6f} m, '
          f'{det.evaluations} designs, {seconds:.1f} s')
    exact, seconds = timed(plan_turnaround, entry_bounds=(4.0, 4.5), ratio_bounds=(2.0, 2.0))
    print(f'bound method: {exact.total_length:.6f} m at r_e = {exact.entry_radius:.6f} m, '
          f'collision-free {exact.collision_free}, {exact.evaluations} designs, {seconds:.1f} s')
    reached = {}
    start = time.perf_counter()

    def on_generation(generation, length, fitness):
        print(f'  generation {generation:3d}: best {length:.6f} m  fitness {fitness:.6f}')
        if 'generation' not in reached and length - optimum <= 1e-4:
            reached.update(generation=generation, seconds=time.perf_counter() - start)

    config = GAConfig(population=8, generations=40, elite=2, patience=40, mutation_decay=0.85)
    plan, seconds = timed(plan_turnaround, entry_bounds=(4.0, 4.5), ratio_bounds=(2.0, 2.0),
                          config=config, on_generation=on_generation, method='ga',
                          should_stop=lambda: 'generation' in reached)
    print(f'GA: {plan.total_length:.6f} m at r_e = {plan.entry_radius:.6f} m, collision-free '
          f'{plan.collision_free}, {plan.evaluations} designs, {seconds:.1f} s, within 1e-4 m: '
          f'{reached or "no"}')


def bench_defaults(pitch_seconds, calibration):
    """Time the default calls; return the names of the targets missed."""
    print(f"== default calls, in numpy calibrations of {calibration * 1e3:.2f} ms (the issue's "
          f'absolute goals pitch 2 s, head speed 0.5 s, states 50 ms: printed only)')
    result = max_head_speed()
    units = CALIBRATION_UNITS // 2          # about as long as a head-speed search
    best = interleaved_best({'speed': max_head_speed,
                             'calibration': lambda: numpy_small(units)}, 5)
    speed_calibrations = best['speed'] * units / best['calibration']
    pitch_calibrations = pitch_seconds / calibration
    print(f'max_head_speed(): {result.head_speed:.9f} m/s, handle {result.handle_index} '
          f'(tied {result.tied_handles}) at t = {result.time:.6f} s, best of 5 '
          f'{best["speed"]:.3f} s = {speed_calibrations:.1f} calibrations (target <= '
          f'{SPEED_CALIBRATIONS:g})')
    print(f'search_pitch(): {pitch_seconds:.3f} s = {pitch_calibrations:.1f} calibrations '
          f'(target <= {PITCH_CALIBRATIONS:g}; from the runs above)')
    scenario = turnaround()
    window = np.arange(-100.0, 100.0 + 1e-9, 1.0)
    scenario.state(window)
    states = [timed(scenario.state, window)[1] for _ in range(7)]
    median_ms = statistics.median(states) * 1e3
    print(f'turnaround states 224 x {window.size}: median {median_ms:.1f} ms (judged in '
          f'bench_kinematics.py)')
    plan, seconds = timed(plan_turnaround)
    print(f'plan_turnaround(): {plan.total_length:.9f} m, ratio {plan.radius_ratio}, entry '
          f'{plan.entry_radius} m, collision-free {plan.collision_free}, can shorten '
          f'{plan.can_shorten}, {plan.evaluations} designs, {seconds:.1f} s')
    missed = []
    if speed_calibrations > SPEED_CALIBRATIONS:
        missed.append(f'max_head_speed {speed_calibrations:.1f} > {SPEED_CALIBRATIONS:g} '
                      'calibrations')
    if pitch_calibrations > PITCH_CALIBRATIONS:
        missed.append(f'search_pitch {pitch_calibrations:.1f} > {PITCH_CALIBRATIONS:g} '
                      'calibrations')
    return missed


def main(argv):
    quick = '--quick' in argv
    pitch_seconds, calibration, pitch_ok = bench_line_searches(quick)
    bound_ok = bench_ga_vs_optimum()
    missed = bench_defaults(pitch_seconds, calibration)
    if '--full' in argv:
        bench_boundary_limited()
    if not pitch_ok:
        missed.append('the Illinois pitch search target (>= 3x the improved golden section): '
                      'certifying the feasible end, a clearance of ~8e-8 m, costs most of its '
                      'time (docs/performance.md)')
    if not bound_ok:
        missed.append(f'the bound method within 1e-4 m in <= 1/{BOUND_RATIO_TARGET:g} of the '
                      'time of the GA')
    for line in missed:
        print('MISSED: ' + line)
    return 1 if missed else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
