"""
The contact searches stop when asked: coil-in limit, earliest contact, least clearance.

Judged by the exception (``Interrupted`` with the reason), never by the clock: the stop check
counts its polls; a search polls many times, and a stop requested from another thread while it
is inside ends it at that poll (``dragon_kinematics.interrupt``).
"""

import threading

from dragon_collision.contact_search import coil_in_limit, earliest_contact, min_clearance_over
from dragon_kinematics.interrupt import Interrupted, stop_when, StopToken
from dragon_kinematics.scenarios import coil_in, turnaround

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
    counting = Polls()
    value, error = run_under(call, counting)
    assert error is None, error
    assert counting.count >= min_polls, counting.count
    stopping = Polls(stop_at=max(counting.count // 2, 1))
    value, error = run_under(call, stopping)
    assert isinstance(error, Interrupted), (value, error)
    assert error.reason == 'stopped by the test' and stopping.count == stopping.stop_at


def test_the_coil_in_limit_stops():
    assert_stoppable(coil_in_limit, 20)


def test_the_earliest_contact_search_stops_in_its_coarse_pass_and_its_halving():
    assert_stoppable(lambda: earliest_contact(coil_in(), 0.0, 420.0), 20)


def test_the_least_clearance_search_stops():
    assert_stoppable(lambda: min_clearance_over(turnaround(), -10.0, 60.0), 20)
