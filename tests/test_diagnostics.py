"""
Diagnostics on /diagnostics: the levels and reasons of each node's status, and the nodes' reports.

The pure status functions are checked on hand-made numbers (every level and its reason); then
nodes in this process (one context per test) report on /diagnostics: a kinematics node asked
for a rate it cannot reach (2000 Hz for 10000 benches: a frame alone takes tens of ms) reports
WARN, a collision node fed a bad frame WARNs about it, a planner counts a refused request, and a
task that raises reports ERROR instead of stopping the node.
"""

from graph_helpers import call_service, wait_for
import pytest

pytestmark = pytest.mark.graph


def test_status_levels_and_reasons():
    from dragon_ros.diagnostics import (collision_status, ERROR, OK, rate_status,
                                        recorder_status, services_status, WARN)
    level, message, values = rate_status(100.0, 89.9, 500, 2)
    assert level == WARN and 'below 90 %' in message and values['pose_subscribers'] == 2
    assert rate_status(100.0, 90.0, 500, 2)[0] == OK
    assert rate_status(100.0, 0.0, 0, 0, 'holding')[0] == OK
    assert rate_status(100.0, 0.0, 9, 1, 'finished')[:2] == (
        OK, 'playback reached t_end; not publishing')
    level, message, _ = rate_status(100.0, 95.0, 9, 1, 'holding the final pose')
    assert level == OK and 'holding the final pose' in message
    assert rate_status(100.0, 50.0, 9, 1, 'holding the final pose')[0] == WARN
    level, message, _ = rate_status(100.0, 95.0, 9, 1, 'paused')
    assert level == OK and 'paused (time_scale 0)' in message
    assert rate_status(100.0, 0.0, 9, 1, 'cannot place the chain')[:2] == (
        ERROR, 'cannot place the chain')
    assert collision_status(0, 0, 0, None, 0, float('nan'))[:2] == (OK, 'waiting for frames')
    assert collision_status(5, 2, 2, 1e-3, 0, 1.0)[0] == WARN
    assert collision_status(5, 2, 0, 1e-3, 0, 1.0)[0] == OK       # old bad frames only
    level, message, values = collision_status(5, 0, 0, 2e-3, 3, 412.0)
    assert (level, message) == (WARN, '3 bench contact(s) in the last frame')
    assert values['last_check_ms'] == pytest.approx(2.0)
    stats = {'coil_in_limit': {'served': 2, 'refused': 1, 'timed_out': 0, 'last_s': 0.1},
             'search_pitch': {'served': 0, 'refused': 0, 'timed_out': 1, 'last_s': 60.0}}
    level, message, values = services_status(stats, ['search_pitch'])
    assert level == WARN and message == '2 requests served, 1 timed out; busy: search_pitch'
    assert values['coil_in_limit.refused'] == 1 and values['workers_busy'] == 'search_pitch'
    stats['search_pitch']['timed_out'] = 0
    assert services_status(stats, [])[0] == OK
    assert recorder_status({'/a': 3}, 30, 1, 0.5, 1.0)[0] == ERROR
    assert recorder_status({'/a': 3}, 30, 0, 3.5, 1.0)[0] == WARN
    assert recorder_status({'/a': 3, '/b': 4}, 30, 0, 0.5, 1.0)[:2] == (OK, '7 messages written')
    assert recorder_status({}, 0, 0, 99.0, 0.0)[0] == OK          # flushing only at close


def test_the_viewers_addresses_are_read_back_from_its_status_only():
    """What the start script and the main job print: the 'servers' status, not a log line."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from dragon_ros.diagnostics import servers_status, SERVERS_TASK, viewer_addresses

    def status(name, values):
        return DiagnosticStatus(name=name, values=[KeyValue(key=k, value=v)
                                                   for k, v in values.items()])
    who = {'node': '/dragon/viewer', 'host': 'h', 'pid': '41', 'started': '1.0'}
    _, message, values = servers_status('http://127.0.0.1:9/', 'ws://127.0.0.1:8')
    assert message == 'page http://127.0.0.1:9/, Foxglove WebSocket ws://127.0.0.1:8'
    array = DiagnosticArray(status=[
        status('kinematics: rate', {'page_url': 'x', 'foxglove_url': 'y'}),  # another task
        status('viewer: ' + SERVERS_TASK, {'page_url': 'http://127.0.0.1:9/'}),  # incomplete
        status('viewer: ' + SERVERS_TASK, dict(values, **who))])
    assert viewer_addresses(array) == [{'page_url': 'http://127.0.0.1:9/',
                                        'foxglove_url': 'ws://127.0.0.1:8', **who}]
    assert viewer_addresses(DiagnosticArray()) == []


def _statuses(node, executor, name, predicate, timeout=60.0):
    """Collect /diagnostics until a status called ``name`` satisfies ``predicate``."""
    from diagnostic_msgs.msg import DiagnosticArray
    found = []

    def on_array(array):
        found.extend(s for s in array.status if s.name == name and predicate(s))
    sub = node.create_subscription(DiagnosticArray, '/diagnostics', on_array, 10)
    try:
        wait_for(lambda: found, timeout, executor)
    finally:
        node.destroy_subscription(sub)
    return found


def _values(status):
    return {kv.key: kv.value for kv in status.values}


def _in_context(ros_node, factory, **parameters):
    from rclpy.parameter import Parameter
    node, executor = ros_node
    subject = factory(context=node.context, parameter_overrides=[
        Parameter(k, value=v) for k, v in parameters.items()])
    executor.add_node(subject)
    return subject


def test_kinematics_warns_when_it_cannot_reach_its_rate(ros_node):
    from diagnostic_msgs.msg import DiagnosticStatus
    from dragon_kinematics.kinematics_node import KinematicsNode
    node, executor = ros_node
    kinematics = _in_context(ros_node, KinematicsNode, n_benches=10000, publish_rate_hz=2000.0,
                             discovery_hold_s=0.0)
    try:
        found = _statuses(node, executor, 'kinematics: playback',
                          lambda s: s.level == DiagnosticStatus.WARN)
        assert found, 'no WARN from the kinematics node'
        status = found[0]
        assert status.hardware_id == 'bench_dragon'
        assert 'below 90 % of the requested 2e+03 Hz' in status.message
        values = _values(status)
        assert float(values['requested_hz']) == 2000.0
        assert float(values['achieved_hz']) < 0.9 * 2000.0
    finally:
        executor.remove_node(kinematics)
        kinematics.destroy_node()


def test_collision_warns_about_bad_frames(ros_node):
    from diagnostic_msgs.msg import DiagnosticStatus
    from dragon_collision.collision_node import CollisionNode
    from geometry_msgs.msg import Pose, PoseArray
    node, executor = ros_node
    collision = _in_context(ros_node, CollisionNode)
    try:
        publisher = node.create_publisher(PoseArray, '/handle_poses', 10)
        assert wait_for(lambda: publisher.get_subscription_count() > 0, 30.0, executor)
        publisher.publish(PoseArray(poses=[Pose()] * 3))  # 3 poses: not a dragon
        found = _statuses(node, executor, 'collision: frame checks',
                          lambda s: s.level == DiagnosticStatus.WARN)
        assert found and found[0].message == (
            '1 bad frame(s) skipped since the last report (1 in all)')
        assert _values(found[0])['frames_checked'] == '0'
        # The next report has nothing new: OK again, the bad frame still counted.
        found = _statuses(node, executor, 'collision: frame checks',
                          lambda s: s.level == DiagnosticStatus.OK)
        assert found and _values(found[0])['bad_frames'] == '1'
    finally:
        executor.remove_node(collision)
        collision.destroy_node()


def test_planner_counts_refused_requests(ros_node):
    from dragon_msgs.srv import CoilInLimit
    from dragon_planner.planner_node import PlannerNode
    node, executor = ros_node
    planner = _in_context(ros_node, PlannerNode)
    try:
        client = node.create_client(CoilInLimit, '/planner/coil_in_limit')
        answer = call_service(node, executor, client, CoilInLimit.Request(pitch=-1.0))
        assert answer is not None and not answer.success
        found = _statuses(node, executor, 'planner: services',
                          lambda s: _values(s).get('coil_in_limit.refused') == '1')
        assert found, 'no report of the refused request'
        values = _values(found[0])
        assert values['coil_in_limit.served'] == '0' and values['coil_in_limit.timed_out'] == '0'
        assert float(values['coil_in_limit.last_duration_s']) >= 0.0
        assert found[0].message.startswith('0 requests served, 0 timed out')
    finally:
        executor.remove_node(planner)
        planner.destroy_node()


def test_a_failing_task_reports_error(ros_node):
    from diagnostic_msgs.msg import DiagnosticStatus
    from dragon_ros.diagnostics import Updater
    node, executor = ros_node
    updater = Updater(node, 'bench_dragon', period_s=0.2)
    updater.add('broken', lambda: 1 / 0)
    found = _statuses(node, executor, 'test_observer: broken', lambda s: True)
    assert found and found[0].level == DiagnosticStatus.ERROR
    assert 'ZeroDivisionError' in found[0].message
