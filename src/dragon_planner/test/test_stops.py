"""
The planner's cores stop when asked: pitch searches, the GA, the maximum head speed.

Judged by the exception or the flag the call ends with, never by the clock: a stop check counts
its polls; a call polls many times, and a stop requested from another thread while it is inside
ends it at that poll (``dragon_kinematics.interrupt``; the checks: tests/stop_checks.py).  The
GA's own ``should_stop`` ends it with its best design so far, even inside a generation; a stop
from outside (the worker's time bound) goes through it as ``Interrupted``.
"""

from dragon_planner.head_speed import max_head_speed
from dragon_planner.pitch_search import search_pitch
from dragon_planner.turnaround_search import plan_turnaround
import pytest
from stop_checks import assert_stoppable, stop_midway


@pytest.mark.parametrize('method', ['illinois', 'golden'])
def test_the_pitch_searches_stop(method):
    assert_stoppable(lambda: search_pitch(0.40, 0.50, tolerance=1e-4, method=method), 20)


def test_the_maximum_head_speed_stops_in_its_grid_and_its_refinement():
    """Limit 20: a grid of 8001 times, placed in eight chunks, then refined."""
    assert_stoppable(lambda: max_head_speed(speed_limit=20.0), 20)


def test_an_outer_stop_goes_through_the_ga():
    """The worker's stop is not the GA's own: it must not be taken for a cancel."""
    assert_stoppable(lambda: plan_turnaround(radius_ratio=20.0, population=6, generations=3,
                                             verify=False), 20)


def test_the_ga_own_stop_answers_the_best_design_so_far_inside_a_generation():
    """Ratio 20 (the chain leaps: the GA must search); should_stop fires inside a design."""
    def plan(polls):
        return plan_turnaround(radius_ratio=20.0, population=6, generations=3, verify=False,
                               should_stop=polls)
    full, (value, error), polls = stop_midway(plan, 20)
    assert error is None, error
    assert value.stopped and not full.stopped
    assert value.evaluations < full.evaluations
    # The best so far is the best of what was evaluated: never better than the full run's.
    assert value.best_fitness[-1] >= full.best_fitness[-1]
    assert value.ratio_note.startswith('radius_ratios 20 were not kept')
