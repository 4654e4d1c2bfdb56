"""A node's ``finish`` runs after the callbacks already handed to the executor's threads."""

import os
import signal
import subprocess
import sys

import pytest

# A timer callback that is still running when SIGINT arrives; ``finish`` (the last work, e.g.
# waiting for readers to acknowledge the last frames) must come after it, or what the callback
# publishes then is never waited for.
NODE = r"""
import os, sys, threading, time
import rclpy
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from dragon_ros.node_runner import FinishesWork, run

class Slow(Node, FinishesWork):
    def __init__(self):
        super().__init__('slow_finish_probe', start_parameter_services=False)
        self.done = threading.Event()
        self.create_timer(0.01, self.tick)
        self.busy = False

    def tick(self):
        if self.busy or self.done.is_set():
            return
        self.busy = True
        print('in callback', flush=True)
        time.sleep(1.0)          # the signal comes in here
        self.done.set()

    def finish(self, executor, hurry):
        print('finish: callback done %s' % self.done.is_set(), flush=True)

sys.exit(run(Slow, 'slow', [], executor_factory=lambda: MultiThreadedExecutor(num_threads=2)))
"""


def test_finish_comes_after_the_running_callback():
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.Popen([sys.executable, '-c', NODE], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout.readline().strip() == 'in callback', proc.stderr.read()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60.0)   # liveness only: it exits within ~1 s
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert 'finish: callback done True' in out, (out, err)


if __name__ == '__main__':
    pytest.main([__file__])
