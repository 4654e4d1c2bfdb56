"""
Every node stops cleanly on SIGINT and on SIGTERM: exit code 0, quickly, no crash on the way.

The recorder's kind of stop is checked on a small node of its own: the runner calls its last
work (``finish``) after the first signal, and a second signal hurries it.

The nodes destroy themselves before rclpy shuts down (``dragon_ros.signals``); with
rclpy's own handlers the kinematics node died with SIGSEGV in about one stop of three. Each
node is asked something over the graph first (a parameter), as a real user would.
"""

import signal
import subprocess
import sys
import textwrap
import time

from dragon_bringup.processes import child_env, NODES as GRAPH_NODES
from graph_helpers import NODE_ARGS, wait_for
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

NODES = [(n.package, n.executable, n.name) for n in GRAPH_NODES if n.name != 'recorder']


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
@pytest.mark.parametrize('package, executable, name', NODES, ids=[n[2] for n in NODES])
def test_node_stops_cleanly_on_a_signal(package, executable, name, sig, ros_node, processes):
    from rclpy.parameter_client import AsyncParameterClient
    node, executor = ros_node
    proc = processes(package, executable, '-p', 'use_sim_time:=false', *NODE_ARGS.get(name, ()))
    client = AsyncParameterClient(node, '/dragon/' + name)
    assert client.wait_for_services(liveness_s(0.3)), proc.output()
    future = client.get_parameters(['use_sim_time'])
    executor.spin_until_future_complete(future, timeout_sec=liveness_s(0.1))
    assert future.done() and future.result().values[0].bool_value is False
    started = time.monotonic()
    proc.popen.send_signal(sig)
    bound = liveness_s(0.1)
    assert wait_for(lambda: proc.popen.poll() is not None, bound), proc.output()
    seconds = time.monotonic() - started
    output = proc.output()
    assert proc.popen.returncode == 0, output
    assert seconds < bound, output
    assert 'Traceback' not in output and 'Fatal' not in output, output
    # rclpy prints this for a callback task that failed unseen (a queued one meeting the
    # executor's destroyed guard condition): a stop a user sees must not say it.
    assert 'never retrieved' not in output, output


# A node whose last work waits for the second signal: it prints where it is, so the test sends
# each signal at a known moment (no timing involved).
FINISHING = textwrap.dedent("""
    import sys, time
    from dragon_ros.node_runner import FinishesWork, run
    from rclpy.node import Node

    class Finishing(Node, FinishesWork):
        def __init__(self):
            super().__init__('finishing')
            self.timer = self.create_timer(0.01, self.tick)

        def tick(self):
            print('spinning', flush=True)
            self.timer.cancel()

        def finish(self, executor, hurry):
            print('finishing', flush=True)
            while not hurry.is_set():
                executor.spin_once(timeout_sec=0.01)   # its callbacks still run meanwhile
            print('hurried', flush=True)

    sys.exit(run(Finishing, 'finishing', []))
""")


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_node_with_last_work_finishes_after_the_first_signal_and_hurries_on_the_second(sig):
    """``node_runner``: the first signal ends the spin and calls ``finish``; the second hurries."""
    proc = subprocess.Popen([sys.executable, '-c', FINISHING], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=child_env())
    try:
        assert proc.stdout.readline().strip() == 'spinning'
        proc.send_signal(sig)
        assert proc.stdout.readline().strip() == 'finishing'
        proc.send_signal(sig)
        assert proc.wait(liveness_s(0.1)) == 0
        rest = proc.stdout.read()
        assert rest.strip() == 'hurried', rest
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
