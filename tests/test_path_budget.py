"""
Every path a client sends is answered in its budget, and the services never wait on one.

The installed kinematics node as a process. A 200-corner zigzag (poses (i, i mod 2): every
corner turns by a right angle, so each link's stretch turns by more than one and the leap scan
runs) is answered within its ``path_budget_s`` plus a liveness margin, while ``get_state`` keeps
answering; the same zigzag latched on the topic is refused once and, after a ``kill -9`` and a
restart, ignored at once with the reason it had, naming the publisher. Bad frame names are
refused as parameters and as a path's frame. Time bounds are liveness bounds (``liveness_s``).
"""

import math
import os
import signal
import time

from graph_helpers import call_service, RosProcess, wait_for
from liveness import liveness_s
import numpy as np
import pytest

pytestmark = pytest.mark.graph

NS = '/path_budget_test'


def _zigzag(n=200):
    return np.array([(float(i), float(i % 2)) for i in range(n)])


def _path(points, frame_id='dragon'):
    from dragon_client.requests import path_of
    return path_of(points, frame_id)


def _kinematics(*parameters):
    args = ['-p', 'publish_rate_hz:=20.0', '-p', 'discovery_hold_s:=0.0']
    for parameter in parameters:
        args += ['-p', parameter]
    return RosProcess('dragon_kinematics', 'kinematics_node', *args, namespace=NS)


def test_the_zigzag_estimate_counts_the_leap_scan_a_straight_line_does_not():
    """Closed form: each zigzag corner turns pi / 2, two of them fit in a 2.86 m head link."""
    from dragon_kinematics.dragon import Dragon
    from dragon_kinematics.route import Route
    from dragon_kinematics.route_request import followability_estimate
    geometry = Dragon().geometry
    zigzag = followability_estimate(Route.from_points(_zigzag()), geometry)
    line = followability_estimate(Route.from_points([(0.0, 0.0), (199.0 * math.sqrt(2), 0)]),
                                  geometry)
    assert 'leap scan' in zigzag.what and 'leap scan' not in line.what
    assert zigzag.placements > 3.0 * line.placements   # the same length, the scan on top


def test_a_zigzag_on_set_path_is_answered_in_its_budget_and_get_state_answers_meanwhile(
        ros_node):
    from dragon_msgs.srv import GetState, SetPath
    node, executor = ros_node
    budget_s = 0.5
    proc = _kinematics('path_budget_s:=%g' % budget_s)
    try:
        set_path = node.create_client(SetPath, NS + '/kinematics/set_path')
        get_state = node.create_client(GetState, NS + '/kinematics/get_state')
        assert set_path.wait_for_service(timeout_sec=liveness_s(3.0)), proc.output()
        assert get_state.wait_for_service(timeout_sec=liveness_s(1.0)), proc.output()
        started = time.monotonic()
        future = set_path.call_async(SetPath.Request(path=_path(_zigzag())))
        latencies = []
        while not future.done() and time.monotonic() - started < liveness_s(2 * budget_s + 1.0):
            asked = time.monotonic()
            state = call_service(node, executor, get_state, GetState.Request(),
                                 timeout=liveness_s(0.5))
            assert state is not None and state.success, proc.output()
            latencies.append(time.monotonic() - asked)
            executor.spin_once(timeout_sec=0.01)
        assert future.done(), 'no answer to set_path: %s' % proc.output()
        answer = future.result()
        assert answer.success or 'budget' in answer.message, answer.message
        assert latencies and max(latencies) <= liveness_s(0.5), latencies
        assert proc.popen.poll() is None
    finally:
        proc.stop()


def _path_status(node):
    from diagnostic_msgs.msg import DiagnosticArray
    messages = []
    subscription = node.create_subscription(
        DiagnosticArray, '/diagnostics', lambda a: messages.extend(
            s.message for s in a.status if s.name == 'kinematics: path'), 10)
    return messages, subscription


def test_a_latched_path_refused_once_is_ignored_after_kill_9_naming_its_publisher(ros_node):
    from nav_msgs.msg import Path
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    node, executor = ros_node
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    publisher = node.create_publisher(Path, NS + '/path', latched)
    publisher.publish(_path(_zigzag()))
    messages, _ = _path_status(node)
    # A budget the zigzag cannot fit: refused up front (or stopped), and remembered.
    proc = _kinematics('path_budget_s:=0.05')
    try:
        assert wait_for(lambda: any('refused' in m for m in messages), liveness_s(5.0),
                        executor), (messages, proc.output())
        assert not any('refused before' in m for m in messages), messages
        first = [m for m in messages if 'refused' in m][-1]
        assert 'budget' in first and node.get_name() in first, first
        os.kill(proc.pid, signal.SIGKILL)
        proc.popen.wait(liveness_s(2.0))
        del messages[:]
        proc = _kinematics('path_budget_s:=0.05')
        assert wait_for(lambda: any('refused before' in m for m in messages), liveness_s(5.0),
                        executor), (messages, proc.output())
        assert node.get_name() in [m for m in messages if 'refused before' in m][-1]
    finally:
        proc.stop()


def test_bad_frame_names_are_refused_as_a_parameter_and_as_a_paths_frame(ros_node):
    from dragon_msgs.srv import SetPath
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    node, executor = ros_node
    proc = _kinematics()
    try:
        setter = node.create_client(SetParameters, NS + '/kinematics/set_parameters')
        for bad, word in (('', 'empty'), ('x' * 1000000, 'longer'), ('a\tb', 'characters')):
            value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=bad)
            answer = call_service(node, executor, setter, SetParameters.Request(
                parameters=[Parameter(name='frame_id', value=value)]), timeout=liveness_s(3.0))
            assert answer is not None and not answer.results[0].successful, proc.output()
            reason = answer.results[0].reason
            assert word in reason and len(reason) < 300, reason
        set_path = node.create_client(SetPath, NS + '/kinematics/set_path')
        line = np.array([(0.0, 0.0), (50.0, 0.0)])
        answer = call_service(node, executor, set_path, SetPath.Request(
            path=_path(line, 'map')), timeout=liveness_s(2.0))
        assert answer is not None and not answer.success and "'map'" in answer.message
        assert "same_frames:=\"['map']\"" in answer.message   # how to declare them the same
        answer = call_service(node, executor, set_path, SetPath.Request(
            path=_path(line, 'dragon')), timeout=liveness_s(2.0))
        assert answer is not None and answer.success, answer.message
        # Declared the same frame (no transform known): taken as it is; 'odom' still refused.
        frames = ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                                string_array_value=['map'])
        answer = call_service(node, executor, setter, SetParameters.Request(
            parameters=[Parameter(name='same_frames', value=frames)]), timeout=liveness_s(3.0))
        assert answer is not None and answer.results[0].successful, answer
        for frame, played in (('map', True), ('odom', False)):
            answer = call_service(node, executor, set_path, SetPath.Request(
                path=_path(line, frame)), timeout=liveness_s(2.0))
            assert answer is not None and answer.success is played, (frame, answer.message)
        too_many = ['f%d' % i for i in range(65)]
        for names, word in ((['map', 'a b'], 'characters'), (too_many, 'at most 64')):
            bad = ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                                 string_array_value=names)
            answer = call_service(node, executor, setter, SetParameters.Request(
                parameters=[Parameter(name='same_frames', value=bad)]), timeout=liveness_s(3.0))
            assert answer is not None and not answer.results[0].successful
            reason = answer.results[0].reason
            assert 'same_frames' in reason and word in reason, reason
    finally:
        proc.stop()


def test_a_path_every_50_ms_leaves_the_stream_at_its_rate(ros_node):
    """150 paths in 7.5 s (each accepted, each restarting the playback): frames as without."""
    from geometry_msgs.msg import PoseArray
    from nav_msgs.msg import Path
    node, executor = ros_node
    proc = _kinematics('loop:=true')
    try:
        stamps = []
        node.create_subscription(PoseArray, NS + '/handle_poses',
                                 lambda m: stamps.append(time.monotonic()), 100)
        publisher = node.create_publisher(Path, NS + '/path', 1)
        assert wait_for(lambda: len(stamps) > 20, liveness_s(5.0), executor), proc.output()

        def frames_per_s(seconds, send):
            del stamps[:]
            started, sent = time.monotonic(), 0
            while time.monotonic() - started < seconds:
                if send and time.monotonic() - started >= 0.05 * sent:
                    bend = 40.0 + 1e-3 * sent          # a new path each time
                    publisher.publish(_path(np.array([(0.0, 0.0), (bend, 0.0), (55.0, 26.0),
                                                      (94.0, 36.0)])))
                    sent += 1
                executor.spin_once(timeout_sec=0.005)
            return len(stamps) / seconds
        alone = frames_per_s(5.0, False)
        with_paths = frames_per_s(7.5, True)
        assert with_paths >= 0.9 * alone, (with_paths, alone)
        assert proc.popen.poll() is None
    finally:
        proc.stop()


def test_thirty_get_state_calls_at_once_are_all_answered(ros_node):
    """Answer every one: rclpy's default service queue keeps 10, the graph's SERVICE_QUEUE."""
    from dragon_msgs.srv import GetState
    from dragon_ros.qos_overrides import service_profile
    node, executor = ros_node
    proc = _kinematics()
    try:
        # The client's queue of answers as deep as the server's of requests (dragon_client's).
        client = node.create_client(GetState, NS + '/kinematics/get_state',
                                    qos_profile=service_profile())
        assert client.wait_for_service(timeout_sec=liveness_s(3.0)), proc.output()
        futures = [client.call_async(GetState.Request(times=[float(t)])) for t in range(30)]
        assert wait_for(lambda: all(f.done() for f in futures), liveness_s(5.0), executor), \
            '%d of 30 answered' % sum(f.done() for f in futures)
        assert all(f.result().success for f in futures)
        times = [f.result().states[0].scenario_time for f in futures]
        assert times == [float(t) for t in range(30)]
    finally:
        proc.stop()
