"""
Issue #25 from outside: every planner request has a budget, a stop, and limits that agree.

The installed planner runs as a process (``RosProcess``); each test sets the parameters it needs
through the node's own parameter service. Defects reproduced here (each was red before its fix):

* D3: ``max_head_speed`` with speed_limit 1000 held 13 GB and computed for minutes after its
  timeout; now it is refused at once with its budget (or answered within it), and a large
  in-budget request is answered without holding gigabytes (peak RSS, VmHWM).
* A timed-out request kept its service "busy" for as long as its computation ran on; now it is
  stopped at a checkpoint and the service answers the next request.
* D5: a cancelled goal ran on to its 60 s timeout (ABORTED); now it ends CANCELED with the best
  design so far.  SIGINT during a running goal printed an RCLError traceback; now it exits 0.
* D4: population 2 was refused (tournament of 3), ga_population accepted values no request may
  ask for.  D10: radius_ratio 20 / 0.05 were silently clipped into [1, 3]; turnaround_radius
  100 was refused naming fields the request does not have.

Expected values come from independent computations: the S-curve length in closed form
R (pi - 2 atan(1 / theta)) / cos(atan(1 / theta)), theta = 2 pi R / pitch (13.621245 m at the
contest's 1.7 m and 4.5 m); handle speeds by finite differences of positions; contacts by
shapely polygons. Time bounds are liveness bounds only.
"""

import math
import time

from graph_helpers import call_service, RosProcess, wait_for, wait_for_node
from liveness import liveness_s
import numpy as np
import pytest
from reliability_helpers import record_figure

pytestmark = pytest.mark.graph

PLANNER = '/dragon/planner/'
# Peak resident memory the planner may reach in these tests (MiB): its normal working set is
# ~150 MiB; speed_limit 100 alone once took it to 1.4 GiB, 1000 to 13 GiB.
PEAK_RSS_MIB = 512


def contest_length(pitch=1.7, radius=4.5):
    """Return the tangent S-curve's length (m) in closed form (not the planner's code)."""
    gamma = math.atan(1.0 / (2.0 * math.pi * radius / pitch))
    return radius * (math.pi - 2.0 * gamma) / math.cos(gamma)


def peak_rss_mib(pid):
    """Peak resident set size (MiB) of a process since it started (VmHWM, /proc)."""
    with open('/proc/%d/status' % pid) as stream:
        for line in stream:
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) / 1024.0
    raise AssertionError('no VmHWM for pid %d' % pid)


@pytest.fixture(scope='module')
def planner():
    proc = RosProcess('dragon_planner', 'planner_node', '-p', 'request_timeout_s:=120.0')
    yield proc
    code, _, output = proc.interrupt()
    assert code == 0, output


@pytest.fixture
def client(planner, ros_node):
    node, executor = ros_node
    assert wait_for_node(node, 'planner', timeout=liveness_s(0.3), executor=executor), \
        planner.output()
    return node, executor


def _call(client, srv_type, name, request, timeout=None):
    node, executor = client
    cli = node.create_client(srv_type, PLANNER + name)
    try:
        response = call_service(node, executor, cli, request,
                                timeout=liveness_s(1.0) if timeout is None else timeout)
    finally:
        node.destroy_client(cli)
    assert response is not None, 'no answer from %s' % name
    return response


def _set(client, **values):
    """Set planner parameters; return the SetParametersResult list."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    request = SetParameters.Request(parameters=[
        Parameter(name, value=value).to_parameter_msg() for name, value in values.items()])
    return list(_call(client, SetParameters, 'set_parameters', request).results)


def _speed_of(handle, t, head_speed):
    """Speed (m/s) of ``handle`` at ``t`` from a 4th-order difference of its positions."""
    from dragon_kinematics.scenarios import turnaround
    h = 1e-3 / max(head_speed, 1.0)
    pos = turnaround(head_speed=head_speed).state(
        np.array([t - 2 * h, t - h, t + h, t + 2 * h])).positions[handle]
    return float(np.linalg.norm((pos[0] - 8 * pos[1] + 8 * pos[2] - pos[3]) / (12 * h)))


def test_d3_speed_limit_1000_is_refused_at_once_with_its_budget(client, planner):
    """At a 5 s bound the grid of 400,001 times x 224 handles cannot fit: refused up front."""
    from dragon_msgs.srv import MaxHeadSpeed
    assert all(r.successful for r in _set(client, request_timeout_s=5.0))
    try:
        started = time.monotonic()
        response = _call(client, MaxHeadSpeed, 'max_head_speed',
                         MaxHeadSpeed.Request(speed_limit=1000.0))
        seconds = time.monotonic() - started
    finally:
        _set(client, request_timeout_s=120.0)
    record_figure('planner: max_head_speed speed_limit 1000 at 5 s bound answered in',
                  '%.2f s' % seconds)
    if response.success:    # a machine fast enough to place 90e6 handles in 5 s
        assert math.isclose(_speed_of(response.handle_index, response.time,
                                      response.head_speed), 1000.0, rel_tol=1e-5)
    else:
        assert 'would need about' in response.message, response.message
        assert 'request_timeout_s' in response.message and 'speed_limit' in response.message
        assert 'timed out' not in response.message
        assert seconds < liveness_s(0.05), 'refused only after %.1f s' % seconds
    assert peak_rss_mib(planner.pid) < PEAK_RSS_MIB


def test_d3_a_large_in_budget_request_is_answered_without_gigabytes(client, planner):
    """speed_limit 100: 40,001 grid times x 224 handles; the handle found moves at 100 m/s."""
    from dragon_msgs.srv import MaxHeadSpeed
    started = time.monotonic()
    response = _call(client, MaxHeadSpeed, 'max_head_speed',
                     MaxHeadSpeed.Request(speed_limit=100.0))
    record_figure('planner: max_head_speed speed_limit 100', '%.2f s, peak RSS %.0f MiB' % (
        time.monotonic() - started, peak_rss_mib(planner.pid)))
    assert response.success, response.message
    assert math.isclose(_speed_of(response.handle_index, response.time, response.head_speed),
                        100.0, rel_tol=1e-5)
    assert peak_rss_mib(planner.pid) < PEAK_RSS_MIB


def test_the_memory_budget_refuses_with_its_parameter(client):
    from dragon_msgs.srv import MaxHeadSpeed
    assert all(r.successful for r in _set(client, request_memory_mb=16))
    try:
        response = _call(client, MaxHeadSpeed, 'max_head_speed', MaxHeadSpeed.Request())
    finally:
        _set(client, request_memory_mb=1024)
    assert not response.success and 'request_memory_mb 16' in response.message, \
        response.message


def _start_contacts(pitch):
    """Shapely polygons of the benches of the coil-in of ``pitch`` at t = 0: any pair touching."""
    from dragon_kinematics.bench import BenchGeometry
    from dragon_kinematics.scenarios import coil_in
    from shapely import STRtree
    from shapely.geometry import Polygon
    geometry = BenchGeometry()
    positions = coil_in(pitch=pitch).state(np.array([0.0])).positions[:, 0, :]
    polygons = []
    for k in range(positions.shape[0] - 1):
        front, rear = positions[k], positions[k + 1]
        axis = (front - rear) / np.linalg.norm(front - rear)
        normal = np.array([-axis[1], axis[0]]) * geometry.width / 2
        p0, p1 = front + geometry.hole_offset * axis, rear - geometry.hole_offset * axis
        polygons.append(Polygon([p0 + normal, p1 + normal, p1 - normal, p0 - normal]))
    first, second = STRtree(polygons).query(polygons, predicate='intersects')
    return int(np.count_nonzero(second > first + 1))


def test_a_timed_out_request_is_stopped_and_its_service_is_free_again(client):
    """
    A 1 s bound on a search of seconds: it times out, is stopped; the next request is served.

    The search's budget counts at least one coarse coil-in per evaluation at pitch_min, here
    0.05 m (inside the circle: one frame), so it is admitted; its evaluations at pitches of
    metres take seconds each.

    The next one (turnaround_radius 100 m, D10: the head starts inside the circle, so only the
    start configuration counts) is checked with shapely: no two non-adjacent benches touch at
    the answer's pitch, some do at the bracket's infeasible end.
    """
    from dragon_msgs.srv import SearchPitch
    assert all(r.successful for r in _set(client, request_timeout_s=1.0))
    try:
        started = time.monotonic()
        heavy = _call(client, SearchPitch, 'search_pitch', SearchPitch.Request(
            pitch_min=0.05, pitch_max=10.0, tolerance=1e-9, method='golden'))
        timed_out_at = time.monotonic()
    finally:
        _set(client, request_timeout_s=120.0)
    record_figure('planner: search_pitch at a 1 s bound: timeout answered after',
                  '%.2f s' % (timed_out_at - started))
    assert not heavy.success and 'timed out after 1 s' in heavy.message, heavy.message
    assert 'stopped' in heavy.message, heavy.message
    response = _call(client, SearchPitch, 'search_pitch', SearchPitch.Request(
        pitch_min=0.3, pitch_max=0.55, tolerance=1e-4, turnaround_radius=100.0))
    record_figure('planner: search_pitch answered again after a timeout in',
                  '%.2f s' % (time.monotonic() - timed_out_at))
    assert response.success, response.message
    assert 'starts inside the turnaround_radius 100 m circle' in response.message
    upper, lower = response.history_upper[-1], response.history_lower[-1]
    assert upper - lower <= 1e-4 and response.pitch == upper
    assert _start_contacts(upper) == 0 and _start_contacts(lower) > 0


def _goal(client, goal, feedback=None):
    from dragon_msgs.action import OptimizeTurnaround
    from rclpy.action import ActionClient
    node, executor = client
    action = ActionClient(node, OptimizeTurnaround, PLANNER + 'plan_turnaround_action')
    assert action.wait_for_server(timeout_sec=liveness_s(0.3))
    send = action.send_goal_async(goal, feedback_callback=feedback)
    executor.spin_until_future_complete(send, timeout_sec=liveness_s(0.3))
    handle = send.result()
    assert handle is not None and handle.accepted
    return action, handle


def _result(client, handle, timeout):
    result = handle.get_result_async()
    client[1].spin_until_future_complete(result, timeout_sec=timeout)
    assert result.done(), 'no result within %g s' % timeout
    return result.result()


def test_d5_a_cancelled_large_goal_ends_canceled_with_the_best_so_far(client):
    """Population 1000 at radius_ratio 20 (the GA must search): cancelled inside generation 0."""
    from action_msgs.msg import GoalStatus
    from dragon_msgs.action import OptimizeTurnaround
    _, handle = _goal(client, OptimizeTurnaround.Goal(radius_ratio=20.0, population=1000))
    wait_for(lambda: False, 3.0, client[1])
    cancelled_at = time.monotonic()
    cancel = handle.cancel_goal_async()
    client[1].spin_until_future_complete(cancel, timeout_sec=liveness_s(0.3))
    outcome = _result(client, handle, liveness_s(0.2))
    record_figure('planner: cancelled goal (population 1000) ended after the cancel in',
                  '%.2f s' % (time.monotonic() - cancelled_at))
    assert outcome.status == GoalStatus.STATUS_CANCELED, outcome.result.message
    assert outcome.result.message.startswith('canceled; best so far'), outcome.result.message
    assert len(outcome.result.arcs) == 2
    assert math.isclose(outcome.result.total_length, contest_length(), abs_tol=1e-6)


def test_d4_population_two_is_served_by_the_service_and_the_action(client):
    from action_msgs.msg import GoalStatus
    from dragon_msgs.action import OptimizeTurnaround
    from dragon_msgs.srv import PlanTurnaround
    response = _call(client, PlanTurnaround, 'plan_turnaround', PlanTurnaround.Request(
        population=2))
    assert response.success, response.message
    assert math.isclose(response.total_length, contest_length(), abs_tol=1e-6)
    assert round(response.total_length, 6) == 13.621245
    _, handle = _goal(client, OptimizeTurnaround.Goal(population=2))
    outcome = _result(client, handle, liveness_s(1.0))
    assert outcome.status == GoalStatus.STATUS_SUCCEEDED, outcome.result.message
    assert math.isclose(outcome.result.total_length, contest_length(), abs_tol=1e-6)


def test_d4_ga_parameter_ranges_equal_the_request_limits(client):
    from dragon_planner.turnaround_requests import MAX_GENERATIONS, MAX_POPULATION
    from dragon_msgs.srv import PlanTurnaround
    refused = _set(client, ga_population=MAX_POPULATION + 1)
    assert not refused[0].successful
    assert not _set(client, ga_generations=MAX_GENERATIONS + 1)[0].successful
    assert all(r.successful for r in _set(client, ga_population=2, ga_generations=2))
    try:
        response = _call(client, PlanTurnaround, 'plan_turnaround', PlanTurnaround.Request())
    finally:
        _set(client, ga_population=12, ga_generations=12)
    assert response.success, response.message


@pytest.mark.parametrize('ratio', [20.0, 0.05])
def test_d10_a_ratio_outside_one_to_three_is_kept_or_refused_with_the_reason(client, ratio):
    """At 20 and 0.05 the chain leaps along the path: the answer says the ratio was not kept."""
    from dragon_msgs.srv import PlanTurnaround
    response = _call(client, PlanTurnaround, 'plan_turnaround', PlanTurnaround.Request(
        radius_ratio=ratio, population=6, generations=3))
    arc1, arc2 = response.arcs if response.success else (None, None)
    if response.success and math.isclose(arc1.radius / arc2.radius, ratio, rel_tol=1e-9):
        return
    assert ('radius_ratios %g were not kept' % ratio) in response.message, response.message
    if response.success:
        assert math.isclose(response.total_length, contest_length(), abs_tol=1e-6)


def test_a_feasible_requested_ratio_is_kept_and_said_optimal(client):
    from dragon_msgs.srv import PlanTurnaround
    response = _call(client, PlanTurnaround, 'plan_turnaround', PlanTurnaround.Request(
        radius_ratio=1.5))
    assert response.success, response.message
    arc1, arc2 = response.arcs
    assert math.isclose(arc1.radius / arc2.radius, 1.5, rel_tol=1e-9)
    assert 'optimal' in response.message and response.collision_free


def test_sigint_during_a_running_goal_exits_cleanly(ros_node):
    """The GA of a large goal is stopped at its next checkpoint; no traceback, exit code 0."""
    from dragon_msgs.action import OptimizeTurnaround
    proc = RosProcess('dragon_planner', 'planner_node', namespace='/sigint')
    try:
        node, executor = ros_node
        assert wait_for_node(node, 'planner', namespace='/sigint', timeout=liveness_s(0.3),
                             executor=executor), proc.output()
        from rclpy.action import ActionClient
        action = ActionClient(node, OptimizeTurnaround,
                              '/sigint/planner/plan_turnaround_action')
        assert action.wait_for_server(timeout_sec=liveness_s(0.3))
        send = action.send_goal_async(OptimizeTurnaround.Goal(radius_ratio=20.0,
                                                              population=1000))
        executor.spin_until_future_complete(send, timeout_sec=liveness_s(0.3))
        assert send.result().accepted
        wait_for(lambda: False, 1.0, executor)
        code, seconds, output = proc.interrupt(timeout=liveness_s(0.2))
        record_figure('planner: SIGINT during a running goal: exit after', '%.2f s' % seconds)
    finally:
        proc.stop()
    assert code == 0, output
    assert 'Traceback' not in output and 'RCLError' not in output, output
