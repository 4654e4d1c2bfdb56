"""
The workspace after set-up: installed executables, typesupport, library paths and discovery.

Each executable is started the way ``ros2 run`` would start it, under /dragon, is seen in the graph
from this (another) process, and exits with code 0 within 5 s of SIGINT. Messages and services of
dragon_msgs cross process boundaries.
"""

import os
import subprocess
import sys
import textwrap
import time

from dragon_bringup.processes import NODES as GRAPH_NODES
from graph_helpers import call_service, executable, NODE_ARGS, wait_for, wait_for_node
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

# The graph's nodes that run on their own (the recorder needs a bag path: test_recorder).
NODES = [(n.package, n.executable, n.name) for n in GRAPH_NODES if n.name != 'recorder']


def test_environment_is_isolated():
    """This run has a reserved domain and keeps discovery on loopback; children inherit both."""
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 1 <= int(os.environ['ROS_DOMAIN_ID']) <= 100


@pytest.mark.parametrize('package,exe,node_name', NODES)
def test_executable_starts_is_seen_and_stops_on_sigint(package, exe, node_name, processes,
                                                       ros_node):
    node, executor = ros_node
    path = executable(package, exe)
    assert path.endswith(os.path.join('install', package, 'lib', package, exe))
    proc = processes(package, exe, *NODE_ARGS.get(node_name, ()))
    seen = wait_for_node(node, node_name, timeout=liveness_s(0.3), executor=executor)
    assert seen, 'node /dragon/%s never appeared; output:\n%s' % (node_name, proc.output())
    environ = open('/proc/%d/environ' % proc.pid, 'rb').read().split(b'\0')
    assert b'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in environ
    assert ('ROS_DOMAIN_ID=%s' % os.environ['ROS_DOMAIN_ID']).encode() in environ
    code, seconds, output = proc.interrupt(timeout=liveness_s(0.1))
    assert code == 0, 'exit code %s after SIGINT; output:\n%s' % (code, output)
    assert seconds < liveness_s(0.1)


PUBLISHER = textwrap.dedent("""
    import sys, time
    import rclpy
    from dragon_msgs.msg import BenchContact, ContactArray
    rclpy.init()
    node = rclpy.create_node('contact_publisher')
    pub = node.create_publisher(ContactArray, '/dragon/test_contacts', 10)
    deadline = time.monotonic() + float(sys.argv[1])  # the test's liveness bound
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    msg = ContactArray()
    msg.header.frame_id = 'dragon'
    msg.scenario_time = 412.5
    msg.pairs_checked = 7
    msg.min_clearance = -0.0125
    msg.contacts = [BenchContact(bench_a=0, bench_b=8, depth=0.0125)]
    msg.contacts[0].normal.x = 1.0
    msg.contacts[0].point.y = -2.5
    for _ in range(50):
        pub.publish(msg)
        time.sleep(0.1)
    node.destroy_node()
    rclpy.shutdown()
""")


def test_contact_array_crosses_processes(ros_node):
    """A ContactArray published by another process arrives intact (typesupport and discovery)."""
    from dragon_msgs.msg import ContactArray
    node, executor = ros_node
    received = []
    node.create_subscription(ContactArray, '/dragon/test_contacts', received.append, 10)
    child = subprocess.Popen([sys.executable, '-c', PUBLISHER, repr(liveness_s(0.3))],
                             env=os.environ.copy())
    try:
        assert wait_for(lambda: received, liveness_s(0.3), executor)
    finally:
        child.kill()
        child.wait()
    msg = received[0]
    assert msg.scenario_time == 412.5 and msg.pairs_checked == 7
    assert msg.min_clearance == -0.0125
    assert [(c.bench_a, c.bench_b, c.depth) for c in msg.contacts] == [(0, 8, 0.0125)]
    assert msg.contacts[0].normal.x == 1.0 and msg.contacts[0].point.y == -2.5


def test_get_state_service_crosses_processes(processes, ros_node):
    """~/get_state of the kinematics process answers this process, for both scenarios."""
    import math
    from dragon_msgs.srv import GetState
    node, executor = ros_node
    processes('dragon_kinematics', 'kinematics_node')
    client = node.create_client(GetState, '/dragon/kinematics/get_state')
    request = GetState.Request(scenario='coil_in', times=[0.0])
    response = call_service(node, executor, client, request, timeout=liveness_s(0.3))
    assert response is not None and response.success, response
    head = response.states[0].handles[0].position
    # The head front handle starts at theta = 32 pi on r = 0.55 theta / (2 pi): exactly (8.8, 0).
    assert math.isclose(head.x, 8.8, abs_tol=1e-12) and abs(head.y) < 1e-12
    assert len(response.states[0].handles) == 224
    assert math.isclose(response.states[0].speeds[0], 1.0, rel_tol=1e-12)
    request = GetState.Request(scenario='turnaround', times=[0.0])
    response = call_service(node, executor, client, request, timeout=liveness_s(0.3))
    assert response is not None and response.success, response.message
    # At t = 0 the head front handle enters the S-curve: on the turnaround circle of radius 4.5 m.
    head = response.states[0].handles[0].position
    assert math.isclose(math.hypot(head.x, head.y), 4.5, abs_tol=1e-9)
    started = time.monotonic()
    bad = call_service(node, executor, client, GetState.Request(scenario='nope'),
                       timeout=liveness_s(0.3))
    assert bad is not None and not bad.success and 'scenario' in bad.message
    assert time.monotonic() - started < liveness_s(0.3)
