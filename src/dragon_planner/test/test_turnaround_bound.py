"""
The bound method of ``plan_turnaround`` and the planner's reuse of evaluated designs.

The length law it rests on (strictly increasing in the entry radius, ratio-free) is checked on
the S-curve built from its tangency conditions (``dragon_kinematics.turnaround_shape``), not on the
closed form; its answers against the closed form and against an independent certified
feasibility check (``design_feasible``: chain continuity and ``earliest_contact``, where the
evaluations use ``min_clearance_over``).
"""

import threading
import time

from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.turnaround_shape import turnaround_curve, TurnaroundShape
from dragon_planner import design_cache, turnaround_verdict
from dragon_planner.design_cache import DesignCache
from dragon_planner.turnaround_bound import ENTRY_TOLERANCE, smallest_entry_radius
from dragon_planner.turnaround_design import s_curve_length
from dragon_planner.turnaround_search import plan_turnaround
from dragon_planner.turnaround_verdict import check_design
import numpy as np
import pytest

PITCH, RADIUS = 1.7, 4.5


def shape(entry_radius, ratio):
    """Return the two-arc shape entering at ``entry_radius`` with R1 / R2 = ``ratio``."""
    return TurnaroundShape(entry_radius, (ratio,))


def s_curve(pitch, entry_radius, ratio):
    """Return the fitted two-arc turnaround."""
    return turnaround_curve(pitch, shape(entry_radius, ratio))


def design_feasible(pitch, entry_radius, ratio, window=None):
    """Return the certified feasibility of a two-arc design (``turnaround_verdict``)."""
    if window is None:
        return turnaround_verdict.design_feasible(pitch, shape(entry_radius, ratio))
    return turnaround_verdict.design_feasible(pitch, shape(entry_radius, ratio), window)


@pytest.mark.parametrize('pitch', [0.55, 1.7, 4.0])
def test_the_length_grows_with_the_entry_radius_whatever_the_ratio(pitch):
    radii = np.linspace(1.0, 6.0, 41)
    for ratio in (0.5, 1.0, 3.0):
        lengths = [s_curve(pitch, r, ratio).total_length for r in radii]
        assert np.all(np.diff(lengths) > 0.0)
        assert lengths == pytest.approx([s_curve(pitch, r, 2.0).total_length for r in radii],
                                        abs=1e-9)


def test_a_feasible_lower_bound_is_the_answer_proven_in_one_evaluation():
    plan = plan_turnaround(radius_ratio=1.0, entry_bounds=(3.5, RADIUS), ratio_bounds=(1.0, 1.0),
                           verify=False)
    assert plan.method == 'bound' and plan.proven_optimal
    assert plan.entry_radius == 3.5 and plan.radius_ratio == 1.0
    assert plan.total_length == pytest.approx(s_curve(PITCH, 3.5, 1.0).total_length, abs=1e-9)
    assert plan.evaluations == 2                      # the requested design, then the bound
    assert design_feasible(PITCH, 3.5, 1.0)          # independent certified check


def test_a_boundary_limited_optimum_is_the_feasibility_threshold():
    plan = plan_turnaround(entry_bounds=(4.0, RADIUS), ratio_bounds=(2.0, 2.0), verify=False)
    assert plan.method == 'bound' and not plan.proven_optimal
    threshold = smallest_entry_radius(PITCH, 2.0, 4.0, RADIUS, ENTRY_TOLERANCE)
    assert abs(plan.entry_radius - threshold.upper) <= 2 * ENTRY_TOLERANCE
    assert design_feasible(PITCH, plan.entry_radius, 2.0)
    assert not design_feasible(PITCH, plan.entry_radius - 2 * ENTRY_TOLERANCE, 2.0)
    assert plan.total_length == pytest.approx(s_curve_length(PITCH, plan.entry_radius),
                                              abs=1e-12)
    assert plan.total_length < s_curve_length(PITCH, RADIUS)


def test_a_stop_answers_the_requested_design():
    plan = plan_turnaround(entry_bounds=(3.0, RADIUS), should_stop=lambda: True, verify=False)
    assert plan.method == 'bound' and plan.stopped and not plan.proven_optimal
    assert (plan.entry_radius, plan.radius_ratio) == (RADIUS, 2.0)


def test_the_ga_stays_available_and_a_bad_method_is_refused():
    plan = plan_turnaround(population=3, generations=2, entry_bounds=(4.0, RADIUS),
                           ratio_bounds=(2.0, 2.0), verify=False, method='ga')
    assert plan.method == 'ga' and 1 <= plan.generations <= 2
    with pytest.raises(ValueError, match='method'):
        plan_turnaround(method='simplex', verify=False)


def test_the_whole_motion_check_skips_only_a_window_proven_free():
    design, free, checked = check_design(PITCH, shape(RADIUS, 2.0), BenchGeometry())
    assert design.clearance_proven and free
    assert design_feasible(PITCH, RADIUS, 2.0, checked)               # nothing skipped
    outside = turnaround_verdict._outside
    assert outside((-100.0, 393.0), (-10.0, 60.0)) == [(-100.0, -10.0), (60.0, 393.0)]
    assert outside((0.0, 5.0), (-10.0, 60.0)) == []
    assert outside((-100.0, 393.0), None) == [(-100.0, 393.0)]


def test_a_planner_reuses_what_its_cache_holds(monkeypatch):
    designs = DesignCache()
    cold = plan_turnaround(designs=designs)
    calls = []
    monkeypatch.setattr(design_cache, 'evaluate_design', lambda *a, **k: calls.append(a))
    monkeypatch.setattr(turnaround_verdict, 'design_feasible', lambda *a, **k: calls.append(a))
    warm = plan_turnaround(designs=designs)
    assert calls == [] and warm.collision_free and warm.seed_optimal
    same = ('entry_radius', 'radius_ratio', 'total_length', 'min_clearance', 'collision_free',
            'checked_window', 'best_fitness', 'evaluations', 'verified')
    assert [getattr(warm, name) for name in same] == [getattr(cold, name) for name in same]
    assert warm.checked_window[0] == -100.0


def test_one_evaluation_however_many_threads_ask(monkeypatch):
    calls = []

    def slow_evaluation(*args):
        calls.append(args)
        time.sleep(0.2)
        return args

    monkeypatch.setattr(design_cache, 'evaluate_design', slow_evaluation)
    designs = DesignCache()
    answers = []
    threads = [threading.Thread(target=lambda: answers.append(designs.evaluate(
        PITCH, shape(4.0, 1.0)))) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(calls) == 1 and len(answers) == 4 and len(set(answers)) == 1
