"""
Where the client's ROS entities live and who spins them: a node of its own, or the caller's.

``OwnNode``: a node in an ``rclpy.Context`` of its own (one DDS participant), spun by a
``SingleThreadedExecutor`` in a private daemon thread; rclpy's signal handlers are not
installed, so SIGINT stays the caller's (a KeyboardInterrupt in its main thread).
``CallerNode``: the caller's node; the client's entities go on it in a callback group of
their own (reentrant), and the caller's executor, spinning the node wherever the caller spins
it, completes the client's futures: the client never adds the node to an executor and never
spins it. Either way the client's methods wait on a ``threading.Event`` (a sync call is never
made inside a callback); work that must run in the executor's thread (an action's goal and
result requests, whose rclpy bookkeeping takes no lock) goes there through ``run``.
"""

import itertools
import os
import threading
import time

import rclpy
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from .errors import DragonUnavailable

__all__ = ['CallerNode', 'OwnNode', 'STALL_S']

#: How long (s) the executor may leave a task of the client's unrun before a call says that
#: nothing spins the node (liveness: a spinning executor runs it within milliseconds).
STALL_S = 5.0
_NUMBERS = itertools.count()


class _Host:
    """What both hosts share: ``node``, ``group``, ``run``, ``ok``, the executor's liveness."""

    node = None
    group = None

    def executor(self):
        """Return the executor that spins the node; DragonUnavailable if none does."""
        raise NotImplementedError

    def ok(self):
        """Whether the node's context is still up."""
        return self.node.context.ok()

    def task(self, fn):
        """
        Hand ``fn`` to the executor's thread; return (its outcome, an Event set when done).

        The outcome is a dict: 'value' or 'error'. An exception stays there: raised out of a
        task, rclpy's executor would raise it out of spin (the caller's, or the private one).
        """
        done, outcome = threading.Event(), {}

        def guarded():
            try:
                outcome['value'] = fn()
            except Exception as error:  # noqa: B902 - handed to the waiting thread
                outcome['error'] = error
            finally:
                done.set()
        self.executor().create_task(guarded)
        return outcome, done

    def run(self, fn, timeout_s):
        """Run ``fn()`` in the executor's thread; return its value (DragonUnavailable if stuck)."""
        outcome, done = self.task(fn)
        deadline = time.monotonic() + min(timeout_s, STALL_S)
        while not done.wait(0.05):
            if not self.ok():
                raise DragonUnavailable('the client is closed')
            if time.monotonic() >= deadline:
                raise DragonUnavailable(self.stalled())
        if 'error' in outcome:
            raise outcome['error']
        return outcome['value']

    def stalled(self):
        """Say why a task did not run: nothing spins the node (or its threads are all busy)."""
        return ('node %s: its executor ran no work of the client for %g s' % (
            self.node.get_fully_qualified_name(), STALL_S))


class OwnNode(_Host):
    """A node of the client's own, in its own context, spun by a private daemon thread."""

    def __init__(self, domain_id=None):
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        name = 'dragon_client_%d_%d' % (os.getpid(), next(_NUMBERS))
        try:
            self.node = rclpy.create_node(name, context=self.context,
                                          start_parameter_services=False)
            self._executor = SingleThreadedExecutor(context=self.context)
            self._executor.add_node(self.node)
        except BaseException:
            rclpy.try_shutdown(context=self.context)
            raise
        self.spin_error = None
        self._thread = threading.Thread(target=self._spin, name=name + ' spin', daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self._executor.spin()
        except ExternalShutdownException:
            pass
        except Exception as error:  # noqa: B902 - said by every later call, never lost
            self.spin_error = error

    def executor(self):
        """Return the private one; DragonUnavailable once its thread has ended."""
        if self.spin_error is not None:
            raise DragonUnavailable('the client stopped spinning: %r' % (self.spin_error,))
        return self._executor

    def ok(self):
        """Whether the context is up and the private thread still spins."""
        return self.context.ok() and self.spin_error is None and self._thread.is_alive()

    def stalled(self):
        """Say why a task did not run (the private thread is stuck: a callback blocks it)."""
        return ("the client's own executor ran nothing for %g s (a callback of yours blocks "
                'it?)' % STALL_S)

    def close(self):
        """Stop the thread, destroy the node and shut the context down (entities go with it)."""
        self._executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=2.0)


class CallerNode(_Host):
    """The caller's node: the client's entities on it, the caller's executor completing them."""

    def __init__(self, node):
        self.node = node
        self.group = ReentrantCallbackGroup()

    def executor(self):
        """Return the caller's executor of the node (DragonUnavailable when it is in none)."""
        executor = self.node.executor
        if executor is None:
            raise DragonUnavailable(
                'node %s is in no executor: add it to one and spin that (in another thread '
                'than the calls), e.g. a MultiThreadedExecutor' % (
                    self.node.get_fully_qualified_name()))
        return executor
