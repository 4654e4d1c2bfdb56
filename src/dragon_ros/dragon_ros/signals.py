"""
SIGINT and SIGTERM for the graph's nodes: stop spinning, destroy the node, then shut rclpy down.

rclpy's own signal handlers shut the context down the moment a signal arrives, while callbacks
may still run and before ``destroy_node()``.  Destroying the publishers of a context already
shut down crashed the kinematics node with SIGSEGV (Fast DDS) in about one stop of three under
the start script, and a wait set built in that window raised RCLError instead of a clean exit.
``init`` keeps rclpy's handlers out: both signals raise KeyboardInterrupt in the main thread,
``spin`` wakes every ``WAKE_PERIOD_S`` so that the signal is seen even when nothing arrives, and
``shutdown`` destroys the node while the context is still valid; a further signal then ends the
process at once (a shutdown that hangs must not leave a node that no signal stops: seen, a
kinematics node spinning on after its start script was killed, with both signals ignored), and
the executor's wait for running callbacks is bounded (``SHUTDOWN_WAIT_S``) and made before
rclpy's ``Executor.shutdown``, which does not wait for them (``rclpy_private.wait_handed_out``).

A node with last work to do before shutdown (the recorder drains what DDS already delivered)
must not have a callback cut in the middle by the KeyboardInterrupt: ``signal_flags.StopFlags``
turns the signals into flags instead, the first one stops the spin (``spin(executor, stop)``),
any later one raises ``hurry``, which that last work polls to cut itself short.
"""

import os
import signal
import sys

import rclpy
from rclpy.signals import SignalHandlerOptions

from .rclpy_private import wait_handed_out
from .signal_flags import SIGNALS

WAKE_PERIOD_S = 0.1
#: Longest wait (s) for running callbacks when the executor shuts down.
SHUTDOWN_WAIT_S = 5.0


def init(args=None):
    """Initialise rclpy without its signal handlers; SIGINT and SIGTERM raise KeyboardInterrupt."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in SIGNALS:
        signal.signal(sig, signal.default_int_handler)


def spin(executor, stop=None):
    """Spin ``executor`` until a signal (KeyboardInterrupt, or ``stop`` raised) or shutdown."""
    while executor.context.ok() and not (stop is not None and stop.is_set()):
        executor.spin_once(timeout_sec=WAKE_PERIOD_S)


def _exit_now(signum, _frame):
    """End the process now: a signal came during shutdown (no Python code runs after it)."""
    os.write(sys.stderr.fileno(), b'signal %d during shutdown: exiting now\n' % signum)
    os._exit(128 + signum)


def shutdown(executor, node):
    """Stop ``executor`` (waits for running callbacks), destroy ``node`` (or None), shut down."""
    for sig in SIGNALS:
        signal.signal(sig, _exit_now)
    wait_handed_out(executor, SHUTDOWN_WAIT_S)   # rclpy's shutdown does not wait for them
    executor.shutdown(timeout_sec=SHUTDOWN_WAIT_S)
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()
