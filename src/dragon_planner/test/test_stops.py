"""
The planner's cores stop when asked: pitch searches, the GA, the maximum head speed.

Judged by the exception or the flag the call ends with, never by the clock: a stop check counts
its polls; a call polls many times, and a stop requested from another thread while it is inside
ends it at that poll (``dragon_kinematics.interrupt``).  The GA's own ``should_stop`` ends it
with its best design so far, even inside a generation; a stop from outside (the worker's time
bound) goes through it as ``Interrupted``.
"""

import threading

from dragon_kinematics.interrupt import Interrupted, stop_when, StopToken
from dragon_planner.head_speed import max_head_speed
from dragon_planner.pitch_search import search_pitch
from dragon_planner.turnaround_search import plan_turnaround
import pytest

# Liveness bound of the waits below: they end on an event long before it.
LIVENESS_S = 60.0


class Polls:
    """A stop check that counts its polls; ``stop_at`` > 0: another thread stops it there."""

    def __init__(self, stop_at=0):
        self.count = 0
        self.stop_at = stop_at
        self.token = StopToken()
        self._inside, self._requested = threading.Event(), threading.Event()

    @property
    def reason(self):
        """Return why the stop was requested; ``stop_when`` names it in ``Interrupted``."""
        return self.token.reason

    def __call__(self):
        self.count += 1
        if self.count == self.stop_at:
            self._inside.set()
            assert self._requested.wait(LIVENESS_S)
        return self.token()

    def stopper(self):
        assert self._inside.wait(LIVENESS_S)
        self.token.request('stopped by the test')
        self._requested.set()


def run_under(call, polls):
    """Run ``call(polls)`` on a thread of its own; return (value, error)."""
    outcome = {}

    def target():
        try:
            outcome['value'] = call(polls)
        except Exception as error:  # noqa: B902 - handed to the test
            outcome['error'] = error
    threads = [threading.Thread(target=target)]
    if polls.stop_at:
        threads.append(threading.Thread(target=polls.stopper))
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(LIVENESS_S)
        assert not thread.is_alive()
    return outcome.get('value'), outcome.get('error')


def outside(call):
    """``call`` under the stop check as an outer scope (as the worker installs it)."""
    def under(polls):
        with stop_when(polls):
            return call()
    return under


def stop_midway(call, min_polls):
    """Run ``call(polls)`` through, then stopped at half its polls: (full value, stopped run)."""
    counting = Polls()
    value, error = run_under(call, counting)
    assert error is None, error
    assert counting.count >= min_polls, counting.count
    stopping = Polls(stop_at=max(counting.count // 2, 1))
    return value, run_under(call, stopping), stopping


@pytest.mark.parametrize('method', ['illinois', 'golden'])
def test_the_pitch_searches_stop(method):
    _, (value, error), _ = stop_midway(outside(lambda: search_pitch(
        0.40, 0.50, tolerance=1e-4, method=method)), 20)
    assert isinstance(error, Interrupted) and error.reason == 'stopped by the test'


def test_the_maximum_head_speed_stops_in_its_grid_and_its_refinement():
    """Limit 20: a grid of 8001 times, placed in eight chunks, then refined."""
    _, (value, error), _ = stop_midway(outside(lambda: max_head_speed(speed_limit=20.0)), 20)
    assert isinstance(error, Interrupted) and error.reason == 'stopped by the test'


def test_an_outer_stop_goes_through_the_ga():
    """The worker's stop is not the GA's own: it must not be taken for a cancel."""
    _, (value, error), _ = stop_midway(outside(lambda: plan_turnaround(
        radius_ratio=20.0, population=6, generations=3, verify=False)), 20)
    assert isinstance(error, Interrupted) and error.reason == 'stopped by the test'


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
