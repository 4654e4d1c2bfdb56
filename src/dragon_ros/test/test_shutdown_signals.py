"""A node whose shutdown hangs still ends on the next signal (it once ignored both)."""

import signal
import subprocess
import sys
import time

import pytest

HANGING_SHUTDOWN = r"""
import sys, time
from dragon_ros import signals

class Hanging:
    def shutdown(self, timeout_sec=None):
        print('shutting down', flush=True)
        time.sleep(600)   # a callback that never returns

signals.shutdown(Hanging(), None)
"""


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_a_hanging_shutdown_ends_the_process(sig):
    proc = subprocess.Popen([sys.executable, '-c', HANGING_SHUTDOWN], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == 'shutting down'
        time.sleep(0.2)
        proc.send_signal(sig)
        code = proc.wait(timeout=60.0)   # liveness only: it exits at once
    finally:
        if proc.poll() is None:
            proc.kill()
    assert code == 128 + sig, proc.stderr.read()
    assert 'during shutdown: exiting now' in proc.stderr.read()
