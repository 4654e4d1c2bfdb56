"""
The only place the nodes touch rclpy's private API, and why each use has no public equivalent.

- ``RCLError``: the exception rcl raises through the C extension (for example, publishing on a
  context already shut down). rclpy exports it only from ``rclpy._rclpy_pybind11``; catching a
  broader ``Exception`` instead would hide real failures.
- ``parameter_overrides(node)``: the overrides (params file, ``-p``) a node was started with.
  rclpy keeps them in ``Node._parameter_overrides`` and offers no accessor; the nodes need them
  to warn about a misspelt key, which rclpy otherwise ignores silently, to check an override
  before declaring it (``override_value``: a bad value can then be refused with the reason
  while the parameter gets its default) and to quote a refused QoS override.
- ``take_pending(subscription, hurry)``: take every message a subscription's reader already
  holds, now, without the executor (``Subscription.handle.take_message``, what the executor
  itself calls, and ``_callback_type``, how it calls the callback). The recorder's drain at a
  stop needs it: an executor's spin runs one ready entity of its choosing (a timer may win
  twice in a row on a loaded machine), so "no message for a while" cannot tell an empty
  reader from a busy executor; rclpy has no public take.
- ``wait_handed_out(executor, timeout_s)``: wait until the work a MultiThreadedExecutor has
  handed to its thread pool is done (``MultiThreadedExecutor._executor``, the pool, and its
  ``_max_workers``). ``Executor.shutdown`` in this rclpy does not wait for it (its ``if not
  self._is_shutdown`` comes right after the line that sets it) and then destroys the guard
  condition a queued handler still triggers when its callback group is busy: the handler
  fails with InvalidHandle and rclpy prints "The following exception was never retrieved" at
  the kinematics node's every other stop. No public call tells when the pool is idle.
- ``QueuedOnceExecutor``: a MultiThreadedExecutor that hands each ready callback to its pool
  once. rclpy's ``_wait_for_ready_callbacks`` yields again every task that is not executing
  yet, so a callback still queued for a pool thread was queued again and again, in a loop that
  kept the GIL from the very thread that would start it (rclpy #1452, fixed upstream by #1547
  after 7.1.6). Measured here: a node's 20 Hz timer stalled for 0.1-2.5 s whenever any of the
  node's subscriptions got a message (its own /diagnostics every second: 13-17 Hz in all).
  This executor queues a task once and, while it waits for a thread, waits for it to start:
  20.1 Hz, no gap over 51 ms. The override is ``_spin_once_impl``, the private step that
  ``spin`` and ``spin_until_future_complete`` call.

Checked against rclpy 7.1.6 (Jazzy); if a release renames them, only this module changes.
"""

import threading

from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ConditionReachedException, ExternalShutdownException
from rclpy.executors import MultiThreadedExecutor, ShutdownException, TimeoutException

__all__ = ['QueuedOnceExecutor', 'RCLError', 'override_value', 'parameter_overrides',
           'take_pending', 'wait_handed_out']


def parameter_overrides(node):
    """Return the names of the parameter overrides ``node`` was started with (a set of str)."""
    return set(node._parameter_overrides)


def override_value(node, name, missing=None):
    """Return the value ``node`` was started with for parameter ``name`` (``missing`` if none)."""
    parameter = node._parameter_overrides.get(name)
    return missing if parameter is None else parameter.value


def take_pending(subscription, hurry):
    """
    Call ``subscription``'s callback on each message its reader holds; return how many.

    Stops when the reader is empty or ``hurry`` (Event-like) is set. The callback gets what the
    executor would give it: the message, and its MessageInfo if it takes two arguments
    (``Subscription._callback_type``, private too).
    """
    from rclpy.subscription import Subscription
    message_only = subscription._callback_type is Subscription.CallbackType.MessageOnly
    taken = 0
    while not hurry.is_set():
        with subscription.handle:
            taken_info = subscription.handle.take_message(subscription.msg_type, subscription.raw)
        if taken_info is None:
            return taken
        subscription.callback(*(taken_info[:1] if message_only else taken_info))
        taken += 1
    return taken


def wait_handed_out(executor, timeout_s):
    """
    Wait at most ``timeout_s`` s until ``executor``'s thread pool ran its work; return whether.

    Called after the last spin, before a node's ``finish`` and before ``executor.shutdown()``
    (module docstring; ``node_runner``). One
    holding task per pool thread is queued behind the work: once every thread holds one, no
    thread runs anything else, so everything queued before is done. Tasks suspended on a future
    (a coroutine waiting for a reply) are not waited for: they are not in the pool. An executor
    without a pool (SingleThreadedExecutor runs its callbacks itself) returns True at once.
    """
    pool = getattr(executor, '_executor', None)
    workers = getattr(pool, '_max_workers', None)
    if pool is None or not workers:
        return True
    barrier = threading.Barrier(workers + 1, timeout=timeout_s)

    def hold():
        try:
            barrier.wait()
        except threading.BrokenBarrierError:
            pass
    try:
        for _ in range(workers):
            pool.submit(hold)
    except RuntimeError:            # the pool is shut down already: nothing runs in it
        return True
    try:
        barrier.wait()
    except threading.BrokenBarrierError:
        return False
    return True


#: How long a spin waits at most for a callback already queued to start (s).
_QUEUED_WAIT_S = 0.05


class QueuedOnceExecutor(MultiThreadedExecutor):
    """
    A MultiThreadedExecutor whose pool holds each ready callback at most once (module docstring).

    Parameters
    ----------
    num_threads : int, optional
        Threads of the pool, as for MultiThreadedExecutor.
    context : rclpy.context.Context, optional
        As for MultiThreadedExecutor.

    """

    def __init__(self, num_threads=None, *, context=None):
        super().__init__(num_threads, context=context)
        self._queued_changed = threading.Condition()
        self._queued = set()    # handed to the pool, not started yet

    def _spin_once_impl(self, timeout_sec=None, wait_condition=lambda: False):
        try:
            handler = self.wait_for_ready_callbacks(timeout_sec, None, wait_condition)[0]
        except (ExternalShutdownException, ShutdownException, TimeoutException,
                ConditionReachedException):
            return
        with self._queued_changed:
            if handler in self._queued:
                # Still waiting for a pool thread: once is enough. Wait for it to start rather
                # than spin (spinning here held the GIL from the thread that would start it).
                self._queued_changed.wait_for(lambda: handler not in self._queued,
                                              timeout=_QUEUED_WAIT_S)
                return
            self._queued.add(handler)
        self._executor.submit(self._started, handler)
        self._futures.append(handler)
        for future in self._futures[:]:
            if future.done():
                self._futures.remove(future)
                future.result()  # raise any exceptions, as MultiThreadedExecutor does

    def _started(self, handler):
        # Out of the queue before it runs: a coroutine task that suspends on a future must be
        # handed out again when the executor yields it to resume.
        with self._queued_changed:
            self._queued.discard(handler)
            self._queued_changed.notify_all()
        handler()
