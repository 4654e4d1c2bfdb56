"""
SIGINT and SIGTERM for the graph's nodes: stop spinning, destroy the node, then shut rclpy down.

rclpy's own signal handlers shut the context down the moment a signal arrives, while callbacks
may still run and before ``destroy_node()``.  Destroying the publishers of a context already
shut down crashed the kinematics node with SIGSEGV (Fast DDS) in about one stop of three under
the start script, and a wait set built in that window raised RCLError instead of a clean exit.
``init`` keeps rclpy's handlers out: both signals raise KeyboardInterrupt in the main thread,
``spin`` wakes every ``WAKE_PERIOD_S`` so that the signal is seen even when nothing arrives, and
``shutdown`` destroys the node while the context is still valid, with further signals ignored.

A node with last work to do before shutdown (the recorder drains what DDS already delivered)
must not have a callback cut in the middle by the KeyboardInterrupt: ``signal_flags.StopFlags``
turns the signals into flags instead, the first one stops the spin (``spin(executor, stop)``),
any later one raises ``hurry``, which that last work polls to cut itself short.
"""

import signal

import rclpy
from rclpy.signals import SignalHandlerOptions

from .signal_flags import SIGNALS

WAKE_PERIOD_S = 0.1


def init(args=None):
    """Initialise rclpy without its signal handlers; SIGINT and SIGTERM raise KeyboardInterrupt."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in SIGNALS:
        signal.signal(sig, signal.default_int_handler)


def spin(executor, stop=None):
    """Spin ``executor`` until a signal (KeyboardInterrupt, or ``stop`` raised) or shutdown."""
    while executor.context.ok() and not (stop is not None and stop.is_set()):
        executor.spin_once(timeout_sec=WAKE_PERIOD_S)


def shutdown(executor, node):
    """Stop ``executor`` (waits for running callbacks), destroy ``node`` (or None), shut down."""
    for sig in SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    executor.shutdown()
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()
