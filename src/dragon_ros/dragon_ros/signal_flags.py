"""
Signals as flags that a loop polls (no rclpy).

The start script's stop and status requests, and the stop of a node that has last work to do
(``node_runner``).
"""

import signal
import time

__all__ = ['SIGNALS', 'SignalFlag', 'StopFlags']

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class SignalFlag:
    """
    A flag a signal handler raises, polled by a loop.

    Not a ``threading.Event``: its ``set()`` takes the lock that its ``wait()`` holds for a
    moment, and a Python signal handler runs in the main thread between two bytecodes, so a
    signal landing inside ``wait()`` can deadlock the thread on itself (the class of bug of
    CPython issue 126434). A plain attribute and ``time.sleep`` take no lock.
    """

    def __init__(self):
        self._raised = False

    def raise_flag(self, *_):
        """Raise the flag (the signature of a signal handler)."""
        self._raised = True

    def clear(self):
        """Lower the flag."""
        self._raised = False

    def is_set(self):
        """Whether the flag is raised."""
        return self._raised

    def wait(self, timeout_s):
        """Sleep ``timeout_s`` (s) unless the flag is raised already."""
        if not self._raised:
            time.sleep(timeout_s)


class StopFlags:
    """SIGINT and SIGTERM as two flags: the first signal raises ``stop``, any later ``hurry``."""

    def __init__(self):
        self.stop = SignalFlag()
        self.hurry = SignalFlag()

    def install(self):
        """Handle both signals from now on (instead of KeyboardInterrupt); return self."""
        for sig in SIGNALS:
            signal.signal(sig, self._on_signal)
        return self

    def _on_signal(self, *_):
        (self.hurry if self.stop.is_set() else self.stop).raise_flag()
