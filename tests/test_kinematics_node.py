"""
The kinematics node in this process: parameters, refusals, get_state, publishing.

Each test has its own context; the node is created with ``context=`` and destroyed after.
Expected values come from closed forms, not from the node's own output.
"""

import math

from graph_helpers import wait_for
from liveness import liveness_s
import numpy as np
import pytest

pytestmark = pytest.mark.graph


@pytest.fixture
def kinematics(ros_context):
    from dragon_kinematics.kinematics_node import KinematicsNode
    from rclpy.executors import SingleThreadedExecutor
    import rclpy
    node = KinematicsNode(context=ros_context, parameter_overrides=[
        rclpy.parameter.Parameter('publish_rate_hz', value=50.0),
        rclpy.parameter.Parameter('time_scale', value=10.0)])
    client = rclpy.create_node('kinematics_client', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    executor.add_node(client)
    yield node, client, executor
    executor.shutdown()
    client.destroy_node()
    node.destroy_node()


def _set(node, **values):
    from rclpy.parameter import Parameter
    return node.set_parameters([Parameter(k, value=v) for k, v in values.items()])


def test_out_of_range_and_inconsistent_parameters_are_refused(kinematics):
    node, _, _ = kinematics
    before = {p: node.get_parameter(p).value
              for p in ('coil_in_pitch', 'head_speed', 'hole_offset', 'width')}
    # The dragon's keys are read-only (one dragon for the whole graph); the playback's are
    # checked: a rate of 0 is outside its range, an inverted window is refused by name.
    for values, word in (({'head_speed': 2.0}, 'read-only'), ({'publish_rate_hz': 0.0}, ''),
                         ({'scenario': 'spiral_dance'}, 'scenario'),
                         ({'hole_offset': 1.2}, 'hole_offset'),
                         ({'coil_in_pitch': 5e-324}, 'coil_in_pitch'),
                         ({'width': 0.36}, 'read-only'),
                         ({'t_start': 5.0, 't_end': 1.0}, 't_start')):
        results = _set(node, **values)
        assert not all(r.successful for r in results), values
        assert word in ' '.join(r.reason for r in results)
    assert {p: node.get_parameter(p).value for p in before} == before


def test_accepted_parameter_change_switches_scenario(kinematics):
    node, _, _ = kinematics
    assert all(r.successful for r in _set(node, scenario='turnaround'))
    t, _ = node.scenario_time()
    assert -100.0 <= t <= -99.0  # the turnaround window starts at -100 s


def test_get_state_matches_closed_forms(kinematics):
    from dragon_msgs.srv import GetState
    from graph_helpers import call_service
    _, client, executor = kinematics
    cli = client.create_client(GetState, '/kinematics/get_state')
    response = call_service(client, executor, cli,
                            GetState.Request(scenario='coil_in', times=[0.0, 10.0]))
    assert response.success, response.message
    b = 0.55 / (2 * math.pi)
    head0, head10 = (s.handles[0].position for s in response.states)
    assert math.isclose(head0.x, 8.8, abs_tol=1e-12)
    # After 10 s at 1 m/s the head has covered 10 m of spiral arc: L(32 pi) - L(theta) = 10.
    arc = (lambda th: 0.5 * b * (th * math.sqrt(1 + th * th) + math.asinh(th)))
    theta = math.atan2(head10.y, head10.x) % (2 * math.pi) + 30 * math.pi
    assert math.isclose(math.hypot(head10.x, head10.y), b * theta, abs_tol=1e-9)
    assert math.isclose(arc(32 * math.pi) - arc(theta), 10.0, abs_tol=1e-9)
    # Consecutive handles are one link apart: 2.86 m behind the head, 1.65 m after that.
    pts = np.array([[p.position.x, p.position.y] for p in response.states[1].handles])
    links = np.hypot(*np.diff(pts, axis=0).T)
    np.testing.assert_allclose(links[0], 2.86, atol=1e-9)
    np.testing.assert_allclose(links[1:], 1.65, atol=1e-9)
    # The pose orientation is the yaw of the bench starting at the handle.
    q = response.states[1].handles[3].orientation
    yaw = math.atan2(pts[3, 1] - pts[4, 1], pts[3, 0] - pts[4, 0])
    assert math.isclose(2 * math.atan2(q.z, q.w), yaw, abs_tol=1e-9) or math.isclose(
        abs(2 * math.atan2(q.z, q.w) - yaw), 2 * math.pi, abs_tol=1e-9)


def test_get_state_refuses_bad_requests(kinematics):
    from dragon_msgs.srv import GetState
    from graph_helpers import call_service
    _, client, executor = kinematics
    cli = client.create_client(GetState, '/kinematics/get_state')
    for request, word in ((GetState.Request(scenario='x'), 'scenario'),
                          (GetState.Request(times=[float('nan')]), 'times must be in'),
                          (GetState.Request(pitch=-1.0), 'pitch'),
                          # D1: finite and positive, but the spiral's b = pitch / 2 pi is 0.
                          (GetState.Request(pitch=5e-324), 'pitch must be 0 (= 0.55 m) or in '
                           '[0.05, 10] m, got 5e-324'),
                          (GetState.Request(pitch=1e-323, scenario='turnaround'), 'pitch'),
                          (GetState.Request(head_speed=5e-324), 'head_speed'),
                          (GetState.Request(times=[2e6]), 'times must be in')):
        response = call_service(client, executor, cli, request)
        assert response is not None and not response.success
        assert word in response.message and response.message
    assert call_service(client, executor, cli, GetState.Request(times=[1.0])).success
    # long past the spiral's centre the head has stopped there, the chain behind it
    late = call_service(client, executor, cli, GetState.Request(times=[1e6]))
    assert late.success and late.states[0].speeds[0] == 0.0
    head = late.states[0].handles[0].position
    assert abs(head.x) < 1e-12 and abs(head.y) < 1e-12


def test_publishes_poses_states_and_markers(kinematics):
    from dragon_msgs.msg import DragonState
    from geometry_msgs.msg import PoseArray
    from visualization_msgs.msg import MarkerArray
    node, client, executor = kinematics
    got = {'poses': [], 'states': [], 'markers': []}
    client.create_subscription(PoseArray, '/handle_poses', got['poses'].append, 10)
    client.create_subscription(DragonState, '/dragon_state', got['states'].append, 10)
    client.create_subscription(MarkerArray, '/kinematics/markers', got['markers'].append, 10)
    assert wait_for(lambda: len(got['poses']) >= 5 and got['states'] and got['markers'],
                    liveness_s(0.3), executor)
    poses, state, markers = got['poses'][-1], got['states'][-1], got['markers'][-1]
    assert len(poses.poses) == 224 and poses.header.frame_id == 'dragon'
    assert len(state.speeds) == 224 and set(state.segments) == {0}   # the coil-in spiral, piece 0
    assert len(markers.markers) == 223
    assert markers.markers[0].scale.x == pytest.approx(3.41)
    assert markers.markers[5].scale.x == pytest.approx(2.20)
    assert markers.markers[5].scale.y == pytest.approx(0.30)
    # The head moves at the head speed: its reported speed is exactly 1 m/s.
    assert state.speeds[0] == pytest.approx(1.0, abs=1e-12)


def test_state_table_is_handle_major_and_matches_get_state(kinematics):
    from dragon_msgs.srv import GetState, GetStateTable
    from graph_helpers import call_service
    _, client, executor = kinematics
    times = [0.0, 10.0, 55.5]
    table = call_service(client, executor, client.create_client(
        GetStateTable, '/kinematics/get_state_table'), GetStateTable.Request(times=times))
    assert table.success, table.message
    states = call_service(client, executor, client.create_client(
        GetState, '/kinematics/get_state'), GetState.Request(times=times)).states
    assert list(table.times) == times and table.handle_count == 224
    count = len(times)
    for name in ('x', 'y', 'yaw', 'vx', 'vy', 'speed', 'segments'):
        assert len(getattr(table, name)) == 224 * count, name
    # Closed form: the head starts at (8.8, 0) and moves at exactly 1 m/s.
    assert math.isclose(table.x[0], 8.8, abs_tol=1e-12) and abs(table.y[0]) < 1e-12
    np.testing.assert_allclose(np.asarray(table.speed)[:count], 1.0, atol=1e-12)
    # Handle k at the j-th time sits at k * T + j, the same values GetState gives.
    for k in (0, 1, 100, 223):
        for j, state in enumerate(states):
            pose = state.handles[k]
            assert table.x[k * count + j] == pose.position.x
            assert table.y[k * count + j] == pose.position.y
            assert math.isclose(math.cos(table.yaw[k * count + j] / 2), pose.orientation.w,
                                abs_tol=1e-15)
            assert table.vx[k * count + j] == state.velocities[k].x
            assert table.speed[k * count + j] == state.speeds[k]


def test_state_table_refuses_over_its_limit_with_the_limit(kinematics):
    from dragon_kinematics.kinematics_node import MAX_TABLE_TIMES
    from dragon_msgs.srv import GetStateTable
    from graph_helpers import call_service
    _, client, executor = kinematics
    cli = client.create_client(GetStateTable, '/kinematics/get_state_table')
    for times, words in (([0.0] * (MAX_TABLE_TIMES + 1), 'at most %d' % MAX_TABLE_TIMES),
                         ([], '1 to %d' % MAX_TABLE_TIMES), ([math.inf], 'times must be in')):
        response = call_service(client, executor, cli, GetStateTable.Request(times=times))
        assert not response.success and words in response.message, response.message
        assert len(response.x) == 0


def test_markers_are_built_only_while_someone_subscribes(kinematics, monkeypatch):
    from dragon_kinematics import kinematics_node
    from geometry_msgs.msg import PoseArray
    from visualization_msgs.msg import MarkerArray
    built = []
    real = kinematics_node.bench_markers
    monkeypatch.setattr(kinematics_node, 'bench_markers',
                        lambda *args: built.append(1) or real(*args))
    node, client, executor = kinematics
    poses = []
    client.create_subscription(PoseArray, '/handle_poses', poses.append, 10)
    assert wait_for(lambda: len(poses) >= 10, liveness_s(0.3), executor)
    assert built == []  # ten frames (and far more than a marker period) with no marker reader
    markers = []
    client.create_subscription(MarkerArray, '/kinematics/markers', markers.append, 10)
    assert wait_for(lambda: markers, liveness_s(0.3), executor)
    assert built and len(markers[0].markers) == 223


def test_first_frame_waits_for_the_named_readers_not_for_any_subscriber(ros_context):
    """An unrelated subscriber must not start playback while a named reader is unmatched."""
    from dragon_kinematics.kinematics_node import KinematicsNode
    from geometry_msgs.msg import PoseArray
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    node = KinematicsNode(context=ros_context, parameter_overrides=[
        Parameter('publish_rate_hz', value=50.0), Parameter('discovery_hold_s', value=0.1),
        Parameter('min_subscribers', value=1), Parameter('wait_for_readers', value=['recorder'])])
    observer = rclpy.create_node('observer', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    nodes = [node, observer]
    try:
        executor.add_node(node)
        executor.add_node(observer)
        seen = []
        observer.create_subscription(PoseArray, 'handle_poses', seen.append, 10)
        # One matched subscriber meets min_subscribers, but it is not the recorder: still held,
        # well past the settle time (0.5 s) once the observer has matched.
        assert wait_for(lambda: node.count_subscribers('handle_poses') == 1, liveness_s(1.0),
                        executor)
        assert not wait_for(lambda: seen, 1.5, executor), 'played before the named reader matched'
        recorder = rclpy.create_node('recorder', context=ros_context)
        nodes.append(recorder)
        executor.add_node(recorder)
        recorded = []
        recorder.create_subscription(PoseArray, 'handle_poses', recorded.append, 10)
        assert wait_for(lambda: recorded and seen, liveness_s(1.0), executor)
    finally:
        executor.shutdown()
        for n in nodes:
            n.destroy_node()


def test_loop_set_after_the_end_repeats_the_playback(kinematics):
    """The stop message says 'set loop:=true to repeat': doing so after t_end plays again."""
    from dragon_msgs.msg import DragonState
    node, client, executor = kinematics   # 50 Hz, x10
    times = []
    client.create_subscription(DragonState, '/dragon_state',
                               lambda m: times.append(m.scenario_time), 100)
    from rclpy.parameter import Parameter
    assert node.set_parameters_atomically([Parameter('t_start', value=1.0),
                                           Parameter('t_end', value=2.0)]).successful
    assert wait_for(lambda: times and times[-1] == 2.0, liveness_s(0.3), executor)   # t_end
    executor.spin_once(timeout_sec=0.2)
    seen = len(times)
    assert all(r.successful for r in _set(node, loop=True))
    # Frames again, from the window's start: t in [1, 2) once more, and more than one pass.
    assert wait_for(lambda: sum(1 for t in times[seen:] if t < 1.5) >= 3, liveness_s(0.3),
                    executor), times[seen:]
    assert all(1.0 <= t <= 2.0 for t in times[seen:])


def test_a_paused_playback_keeps_the_rate_with_the_pose_standing(kinematics):
    """time_scale 0: the same scenario time and pose at 50 Hz, velocities 0; then it goes on."""
    from dragon_msgs.msg import DragonState
    node, client, executor = kinematics   # 50 Hz, x10
    states = []
    client.create_subscription(DragonState, '/dragon_state', states.append, 100)
    assert wait_for(lambda: len(states) > 5, liveness_s(1.0), executor)
    assert all(r.successful for r in _set(node, time_scale=0.0))
    paused_at = len(states)
    assert wait_for(lambda: len(states) >= paused_at + 15, liveness_s(1.0), executor)
    held = states[paused_at + 2:]          # frames on their way at the change may still move
    assert len({m.scenario_time for m in held}) == 1, [m.scenario_time for m in held[:5]]
    assert all(max(m.speeds) == 0.0 and all(v.x == v.y == 0.0 for v in m.velocities)
               for m in held)
    playback = [st for st in node._diagnostics.statuses() if st.name.endswith(': playback')]
    assert 'paused (time_scale 0)' in playback[0].message, playback
    assert all(r.successful for r in _set(node, time_scale=10.0))
    resumed = len(states)
    assert wait_for(lambda: len(states) >= resumed + 5, liveness_s(1.0), executor)
    assert states[-1].scenario_time > held[-1].scenario_time and max(states[-1].speeds) > 0.0


def test_past_the_end_the_final_pose_is_held_at_the_rate_standing(kinematics):
    """A fixed-rate topic keeps its rate: t_end's pose again and again, velocities 0."""
    from dragon_msgs.msg import DragonState
    from rclpy.parameter import Parameter
    node, client, executor = kinematics   # 50 Hz, x10
    states = []
    client.create_subscription(DragonState, '/dragon_state', states.append, 100)
    assert node.set_parameters_atomically([Parameter('t_start', value=1.0),
                                           Parameter('t_end', value=2.0)]).successful
    assert wait_for(lambda: sum(1 for m in states if m.scenario_time == 2.0) >= 10,
                    liveness_s(1.0), executor), [m.scenario_time for m in states[-5:]]
    held = [m for m in states if m.scenario_time == 2.0][1:]
    assert all(max(m.speeds) == 0.0 and all(v.x == v.y == 0.0 for v in m.velocities)
               for m in held)
    assert all(m.handles[0].position == held[0].handles[0].position for m in held)
    # stop_at_end: publishing stops at t_end, as before this parameter.
    assert all(r.successful for r in _set(node, stop_at_end=True, t_end=1.5))
    assert wait_for(lambda: node._stopped, liveness_s(1.0), executor)
    # Frames already on their way still arrive; then none (at 50 Hz, 0.5 s holds 25).
    stopped_at = len(states)
    wait_for(lambda: False, 0.5, executor)
    settled = len(states)
    assert settled - stopped_at <= 2, settled - stopped_at
    wait_for(lambda: False, 0.5, executor)
    assert len(states) == settled
