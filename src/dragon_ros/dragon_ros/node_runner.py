"""
One way to run a node process: init, spin, SIGINT / SIGTERM, shutdown, exit code.

``run(factory)`` is every node's ``main``: rclpy is initialised without its signal handlers
(``signals``), the node is built inside the guarded block (a signal while it is still setting
up exits cleanly too), spun until SIGINT / SIGTERM, then the executor is shut down and the node
destroyed while the context is still valid; a node that declares ``StopsWork`` (the planner:
its running computations stop at their next checkpoint) has its ``stop_work()`` called first.
A node that declares ``FinishesWork`` (``factory`` is its class; the recorder: it drains what
DDS already delivered, then closes its bag) is stopped by flags instead of a KeyboardInterrupt,
from before it is built, so that neither its set-up nor a callback is cut in the middle
(``signal_flags.StopFlags``); after the first signal ``finish`` runs with the executor, and a
second SIGINT / SIGTERM raises ``hurry`` (``is_set()``), which it polls to cut its work short.
``finish`` starts once the callbacks already handed to the executor's threads have returned
(``rclpy_private.wait_handed_out``): a frame a timer was publishing at the signal is then among
those it waits for.
``-h`` / ``--help`` anywhere on the command line prints the node's usage (``node_help``: its
parameters with ranges, topics, services, ROS arguments) and returns 0 before anything else:
no rclpy context, no node, no file.
Exit codes: 0
after a signal or the usage, ``EXIT_CONFIG_ERROR`` (2) when the node refuses its configuration
(``ConfigError``: one line on stderr, no traceback), 2 as well when rcl refuses the command line
itself or ROS_DOMAIN_ID names a domain DDS cannot use (``domain_id``).

>>> EXIT_CONFIG_ERROR
2
"""

import sys
from typing import Protocol

from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from . import domain_id, node_help, signals
from .errors import ConfigError, EXIT_CONFIG_ERROR
from .rclpy_private import RCLError, wait_handed_out
from .signal_flags import StopFlags

__all__ = ['run', 'EXIT_CONFIG_ERROR', 'FinishesWork', 'StopsWork']


class StopsWork(Protocol):
    """A node with long work of its own, stopped before the node is destroyed."""

    def stop_work(self):
        """Stop every running computation and wait (bounded) for its callbacks to return."""


class FinishesWork(Protocol):
    """A node with last work after the stop signal, while its executor still spins."""

    def finish(self, executor, hurry):
        """Do the last work; poll ``hurry.is_set()`` (a second signal) to cut it short."""


def run(factory, name, args=None, executor_factory=SingleThreadedExecutor, node_type=None):
    """
    Run the node ``factory()`` builds until a signal; return the process exit code.

    Parameters
    ----------
    factory : callable
        Builds the node (no arguments); may raise ``ConfigError``. A node class that declares
        ``FinishesWork`` does last work after the stop (module docstring).
    name : str
        Prefixes the one line printed for a configuration error.
    args : list of str, optional
        Command-line arguments for rclpy (None: ``sys.argv``).
    executor_factory : callable
        Builds the executor (e.g. ``lambda: MultiThreadedExecutor(num_threads=4)``).
    node_type : type, optional
        The class of the node ``factory`` builds, when ``factory`` is not that class itself:
        its declared hooks (``FinishesWork``) decide how the node is stopped.

    Returns
    -------
    int
        0 after SIGINT / SIGTERM or the usage (``--help``), 2 for a configuration error.

    """
    argv = sys.argv if args is None else args
    if node_help.wants_help(argv):
        print(node_help.usage(factory, name, argv), end='', flush=True)
        return 0
    unusable = domain_id.problem()
    if unusable:   # else Fast DDS ends the process inside node creation, without a reason
        print('%s: cannot initialise ROS: %s' % (name, unusable), file=sys.stderr)
        return EXIT_CONFIG_ERROR
    try:
        signals.init(args=args)
    except RCLError as error:   # rcl refuses a malformed --ros-args
        print('%s: cannot initialise ROS: %s' % (name, error), file=sys.stderr)
        return EXIT_CONFIG_ERROR
    node = None
    # A signal while the node is still being built must not cut it either: flags from here on.
    flags = StopFlags().install() if _declares(node_type or factory, FinishesWork) else None
    executor = executor_factory()
    try:
        node = factory()
        executor.add_node(node)
        signals.spin(executor, flags.stop if flags else None)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as error:
        print('%s: %s' % (name, error), file=sys.stderr, flush=True)
        return EXIT_CONFIG_ERROR
    finally:
        if node is not None and _declares(type(node), StopsWork):
            node.stop_work()   # long work ends before its node is destroyed under it
        if flags is not None and node is not None:
            flags.stop.raise_flag()   # from here on a signal only hurries the last work
            # A callback a worker thread still runs (a frame being published) comes first:
            # finish waits for what was published, so it must not start before the last one.
            wait_handed_out(executor, signals.SHUTDOWN_WAIT_S)
            node.finish(executor, flags.hurry)
        signals.shutdown(executor, node)  # destroy the node, then rclpy.try_shutdown()
    return 0


def _declares(factory, protocol):
    """Whether ``factory`` is a class that declares ``protocol`` (subclasses it)."""
    return isinstance(factory, type) and protocol in factory.__mro__
