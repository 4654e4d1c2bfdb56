"""
One computation at a time on its own thread, waited for within a time bound (no rclpy here).

Each of the planner node's services and its action owns a ``BoundedWorker``: the ROS callback
hands the computation to the worker and waits at most the request's time bound, so it always
answers.  Python cannot stop a thread from outside, so the stop is cooperative: the worker
runs each computation under a stop token of its own (``dragon_kinematics.interrupt``), whose
checkpoints sit in every long loop of the cores.  On a timeout, a shutdown or ``stop()`` the
worker requests the stop and waits up to ``STOP_GRACE_S`` for the computation to end at its
next checkpoint, so the service is free again when the caller answers.  A computation that
does not end by then (a loop without a checkpoint) is abandoned on its daemon thread (it never
keeps the process alive after SIGINT, which a thread pool's joined workers would), and until
it ends the worker refuses new work as busy instead of piling up threads.

A computation's value comes back to the caller, and the worker is free again:

>>> worker = BoundedWorker('demo')
>>> worker.run(lambda: 6 * 7, timeout_s=5.0), worker.busy
(42, False)
"""

import threading
import time

from dragon_kinematics.interrupt import Interrupted, stop_when, StopToken

__all__ = ['BoundedWorker', 'describe_failure', 'WorkerBusy', 'WorkerStopped', 'WorkerTimeout',
           'STOP_GRACE_S']

#: Seconds between two looks at ``running()`` while waiting.
POLL_S = 0.1
#: Seconds a stopped computation is given to reach its next checkpoint and end.
STOP_GRACE_S = 2.0


class WorkerBusy(ValueError):
    """An earlier computation overran its time bound and still runs."""


class WorkerStopped(ValueError):
    """The wait ended because the process is shutting down."""


class WorkerTimeout(TimeoutError):
    """The computation did not end within its time bound; it was stopped (or abandoned)."""


def _always():
    return True


class BoundedWorker:
    """
    Run computations one at a time on a daemon thread, each waited for within a time bound.

    Parameters
    ----------
    name : str
        Names the thread and the refusals (e.g. the service name).
    bound_name : str
        What the time bound is called where the caller sets it (named in a timeout refusal).

    """

    def __init__(self, name, bound_name='time bound'):
        self.name = name
        self.bound_name = bound_name
        self._thread = None
        self._token = None
        self._lock = threading.Lock()

    @property
    def busy(self):
        """Whether a computation (an abandoned one, between calls) still runs."""
        thread = self._thread
        return thread is not None and thread.is_alive()

    def stop(self, reason='stopped'):
        """Ask the running computation (if any) to stop at its next checkpoint."""
        token = self._token
        if token is not None:
            token.request(reason)

    def run(self, work, timeout_s, running=_always):
        """
        Run ``work()`` on the worker's thread; return what it returns.

        Parameters
        ----------
        work : callable
            The computation, no arguments. It must not touch objects the caller uses after a
            timeout (it may still run then).
        timeout_s : float
            Time bound (s) of the wait.
        running : callable
            Polled every ``POLL_S`` while waiting; False ends the wait (process shutting down).

        Returns
        -------
        object
            The value ``work()`` returned.

        Raises
        ------
        WorkerBusy
            An earlier computation still runs (nothing was started).
        WorkerTimeout
            ``work()`` did not end within ``timeout_s``; it was asked to stop and given
            ``STOP_GRACE_S`` to end (``busy`` says whether it did).
        WorkerStopped
            ``running()`` turned false before ``work()`` ended (stopped the same way).
        BaseException
            Whatever ``work()`` raised, raised again here (``Interrupted`` after ``stop()``).

        """
        outcome = {}
        token = StopToken()

        def target():
            try:
                with stop_when(token):
                    outcome['value'] = work()
            except BaseException as error:  # noqa: B902 - handed to the waiting caller
                outcome['error'] = error
        with self._lock:
            if self.busy:
                raise WorkerBusy('busy: an earlier %s request overran its time bound and is '
                                 'still running; try again later' % self.name)
            self._token = token
            thread = self._thread = threading.Thread(target=target, name=self.name,
                                                     daemon=True)
            thread.start()
        deadline = time.monotonic() + timeout_s
        while thread.is_alive() and time.monotonic() < deadline:
            thread.join(POLL_S)
            if not running():
                self._settle(thread, token, 'the planner is shutting down')
                raise WorkerStopped('the planner is shutting down')
        if thread.is_alive():
            reason = 'timed out after %g s (%s)' % (timeout_s, self.bound_name)
            ended = self._settle(thread, token, reason)
            raise WorkerTimeout(reason + ('; stopped' if ended else
                                          '; still running, the service stays busy'))
        if 'error' in outcome:
            raise outcome['error']
        return outcome['value']

    @staticmethod
    def _settle(thread, token, reason):
        """Request the stop, wait up to STOP_GRACE_S for the thread; return whether it ended."""
        token.request(reason)
        thread.join(STOP_GRACE_S)
        return not thread.is_alive()


def describe_failure(error):
    """
    Say why a computation gave no answer.

    Parameters
    ----------
    error : Exception
        What ``BoundedWorker.run`` raised.

    Returns
    -------
    tuple of (str, bool)
        The reason for the caller, and whether the failure was foreseen: a refusal (bad
        request, over budget, busy, timeout, shutdown, a stop, a chain that cannot be placed:
        ValueError, WorkerTimeout or Interrupted) rather than a bug, which the caller should
        log with its traceback.

    """
    if isinstance(error, (ValueError, WorkerTimeout, Interrupted)):
        return str(error) or type(error).__name__, True
    return 'internal error: %s: %s' % (type(error).__name__, error), False
