"""
The cooperative stop: stop checks per thread, nesting, and the kinematics loops that poll them.

A stop is judged by the exception the computation raises (``Interrupted`` with the reason given),
never by the clock: a check counts its polls, and a stop requested from another thread while the
computation is inside it must end that computation at that poll.
"""

import threading

from dragon_kinematics.chain import place_chain
from dragon_kinematics.interrupt import checkpoint, Interrupted, stop_requested, stop_when
from dragon_kinematics.interrupt import StopToken
from dragon_kinematics.roots import bounded_minimum, bracketed_root
from dragon_kinematics.scenarios import turnaround
import numpy as np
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
            self._inside.set()          # the computation is inside: let the other thread stop
            assert self._requested.wait(LIVENESS_S)
        return self.token()

    def stopper(self):
        """Run on another thread: wait until the computation is inside, then stop it."""
        assert self._inside.wait(LIVENESS_S)
        self.token.request('stopped by the test')
        self._requested.set()


def run_under(call, polls):
    """Run ``call`` on a thread of its own under ``polls``; return (value, error)."""
    outcome = {}

    def target():
        try:
            with stop_when(polls):
                outcome['value'] = call()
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


def assert_stoppable(call, min_polls):
    """``call`` polls at least ``min_polls`` times; a stop from another thread midway ends it."""
    counting = Polls()
    value, error = run_under(call, counting)
    assert error is None, error
    assert counting.count >= min_polls, counting.count
    stopping = Polls(stop_at=max(counting.count // 2, 1))
    value, error = run_under(call, stopping)
    assert isinstance(error, Interrupted), (value, error)
    assert error.reason == 'stopped by the test' and stopping.count == stopping.stop_at
    return counting.count


def test_no_check_installed_means_no_stop():
    checkpoint()
    assert not stop_requested()


def test_a_check_is_local_to_its_thread():
    seen = {}
    with stop_when(lambda: True, 'here only'):
        assert stop_requested()
        worker = threading.Thread(target=lambda: seen.update(other=stop_requested()))
        worker.start()
        worker.join(LIVENESS_S)
    assert seen == {'other': False} and not stop_requested()


def test_nested_checks_name_the_scope_that_fired():
    outer_token = StopToken()
    with stop_when(outer_token) as outer:
        with stop_when(lambda: False, 'inner') as inner:
            checkpoint()
            outer_token.request('outer stop')
            with pytest.raises(Interrupted) as caught:
                checkpoint()
    assert caught.value.scope is outer and caught.value.scope is not inner
    assert caught.value.reason == 'outer stop'


def test_interrupted_is_no_value_error():
    """The cores' ``except ValueError`` (ChainError) around a placement must not swallow it."""
    assert not issubclass(Interrupted, ValueError)


def test_a_long_placement_stops_between_its_chunks():
    """5000 times: five chunks of the bounded-memory placement, a checkpoint before each."""
    scenario = turnaround(head_speed=1.0)
    links = scenario.geometry.link_lengths()
    head = scenario.head_s(np.linspace(-50.0, 50.0, 5000))
    assert_stoppable(lambda: place_chain(scenario.route, head, links), 5)


def test_the_scalar_searches_stop_at_their_steps():
    assert_stoppable(lambda: bracketed_root(lambda x: x ** 3 - 2.0, 0.0, 2.0, 1e-14), 5)
    assert_stoppable(lambda: bounded_minimum(lambda x: (x - 0.3) ** 2, 0.0, 2.0, 1e-12), 5)
