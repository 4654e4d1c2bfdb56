"""The planner's bounded worker: answers, errors, time bound, busy after an overrun, shutdown."""

import threading
import time

from dragon_kinematics.interrupt import checkpoint, Interrupted
from dragon_planner.bounded_worker import BoundedWorker, describe_failure
from dragon_planner.bounded_worker import WorkerBusy, WorkerStopped, WorkerTimeout
import pytest

# Liveness bound of the waits below: they end on an event long before it.
LIVENESS_S = 60.0


def test_returns_the_value_on_a_thread_of_its_own():
    worker = BoundedWorker('square')
    caller = threading.current_thread()
    value = worker.run(lambda: (7 * 7, threading.current_thread() is not caller), LIVENESS_S)
    assert value == (49, True)
    assert not worker.busy


def test_raises_what_the_work_raised():
    worker = BoundedWorker('fails')

    def work():
        raise KeyError('missing')
    with pytest.raises(KeyError, match='missing'):
        worker.run(work, LIVENESS_S)
    assert worker.run(lambda: 'again', LIVENESS_S) == 'again'


def test_an_overrun_is_abandoned_and_keeps_the_worker_busy_until_it_ends():
    worker = BoundedWorker('slow', 'request_timeout_s')
    release, ended = threading.Event(), threading.Event()

    def work():
        release.wait(LIVENESS_S)
        ended.set()
    with pytest.raises(WorkerTimeout, match=r'timed out after 0.05 s \(request_timeout_s\)'):
        worker.run(work, 0.05)
    assert worker.busy and not ended.is_set()
    with pytest.raises(WorkerBusy, match='busy: an earlier slow request'):
        worker.run(lambda: 'not started', LIVENESS_S)
    release.set()
    assert ended.wait(LIVENESS_S)
    deadline = time.monotonic() + LIVENESS_S
    while worker.busy and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not worker.busy
    assert worker.run(lambda: 'free again', LIVENESS_S) == 'free again'


def test_the_wait_ends_when_running_turns_false():
    worker = BoundedWorker('stopping')
    release = threading.Event()
    with pytest.raises(WorkerStopped, match='shutting down'):
        worker.run(lambda: release.wait(LIVENESS_S), LIVENESS_S, running=lambda: False)
    release.set()


def cooperative(started=None):
    """Return a computation that never ends by itself, only at its checkpoint."""
    def work():
        if started is not None:
            started.set()
        while True:
            checkpoint()
            time.sleep(0.001)
    return work


def test_a_timeout_stops_a_cooperative_computation_and_frees_the_worker():
    """Was: abandoned, busy until it ended by itself (minutes for a large request)."""
    worker = BoundedWorker('cooperative', 'request_timeout_s')
    with pytest.raises(WorkerTimeout, match=r'timed out after 0.05 s \(request_timeout_s\); '
                                            r'stopped'):
        worker.run(cooperative(), 0.05)
    assert not worker.busy
    assert worker.run(lambda: 'free again', LIVENESS_S) == 'free again'


def test_stop_ends_the_running_computation_with_interrupted():
    worker = BoundedWorker('cancelled')
    started = threading.Event()

    def cancel():
        assert started.wait(LIVENESS_S)
        worker.stop('goal canceled')
    threading.Thread(target=cancel, daemon=True).start()
    with pytest.raises(Interrupted, match='goal canceled'):
        worker.run(cooperative(started), LIVENESS_S)
    assert not worker.busy


def test_a_shutdown_stops_a_cooperative_computation():
    worker = BoundedWorker('stopping')
    with pytest.raises(WorkerStopped, match='shutting down'):
        worker.run(cooperative(), LIVENESS_S, running=lambda: False)
    assert not worker.busy


@pytest.mark.parametrize('error,reason,foreseen', [
    (ValueError('pitch must be finite'), 'pitch must be finite', True),
    (WorkerTimeout('timed out after 1 s (t)'), 'timed out after 1 s (t)', True),
    (WorkerBusy('busy: x'), 'busy: x', True),
    (Interrupted('goal canceled'), 'goal canceled', True),
    (ValueError(), 'ValueError', True),
    (ZeroDivisionError('division by zero'), 'internal error: ZeroDivisionError: division by zero',
     False),
])
def test_describe_failure(error, reason, foreseen):
    assert describe_failure(error) == (reason, foreseen)
