"""
Stop checks that count their polls, for the cores' stop tests (``dragon_kinematics.interrupt``).

A stop is judged by the exception or the flag a computation ends with, never by the clock: a
check counts its polls; a computation polls many times, and a stop requested from another
thread while the computation is inside a poll must end it at that poll. Used by the stop tests
of dragon_kinematics, dragon_collision and dragon_planner (this folder is on pytest's path).
"""

import threading

from dragon_kinematics.interrupt import Interrupted, stop_when, StopToken

# Liveness bound of the waits below: they end on an event long before it.
LIVENESS_S = 60.0
#: The reason the stopping thread gives (``Interrupted.reason``).
REASON = 'stopped by the test'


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
        self.token.request(REASON)
        self._requested.set()


def run_under(call, polls):
    """Run ``call(polls)`` on a thread of its own (a stopper beside it); return (value, error)."""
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
    """Return ``call()`` as a call of the polls, installed around it (as a worker installs it)."""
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


def assert_stoppable(call, min_polls):
    """``call()`` polls at least ``min_polls`` times; a stop from another thread midway ends it."""
    _, (value, error), stopping = stop_midway(outside(call), min_polls)
    assert isinstance(error, Interrupted), (value, error)
    assert error.reason == REASON and stopping.count == stopping.stop_at
