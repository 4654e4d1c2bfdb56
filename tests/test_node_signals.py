"""
Every node stops cleanly on SIGINT and on SIGTERM: exit code 0, quickly, no crash on the way.

The nodes destroy themselves before rclpy shuts down (``dragon_ros.signals``); with
rclpy's own handlers the kinematics node died with SIGSEGV in about one stop of three. Each
node is asked something over the graph first (a parameter), as a real user would.
"""

import signal
import time

from dragon_bringup.processes import NODES as GRAPH_NODES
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
