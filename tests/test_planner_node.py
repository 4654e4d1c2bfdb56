"""
The planner node as a separate process: answers, refusals, concurrency, plan and GA action.

The contest's answers through its services, refusals, concurrency, the transient-local plan and
the GA action.

The answers are checked against computations made here independently of the planner's code path:
shapely polygons for contacts, high-order finite differences of positions for speeds, and the
closed-form tangency conditions of the S-curve.
"""

import math
import time

from graph_helpers import call_service, wait_for, wait_for_node
from liveness import liveness_s
import numpy as np
import pytest

pytestmark = pytest.mark.graph


@pytest.fixture(scope='module')
def planner():
    """One planner process for the module (answers are deterministic; requests are independent)."""
    from graph_helpers import RosProcess
    proc = RosProcess('dragon_planner', 'planner_node', '-p', 'request_timeout_s:=120.0')
    yield proc
    code, seconds, output = proc.interrupt()
    assert code == 0, output


@pytest.fixture
def client(planner, ros_node):
    node, executor = ros_node
    assert wait_for_node(node, 'planner', timeout=liveness_s(0.3), executor=executor), \
        planner.output()
    return node, executor


def _call(client, srv_type, name, request, timeout=60.0):
    node, executor = client
    cli = node.create_client(srv_type, '/dragon/planner/' + name)
    response = call_service(node, executor, cli, request, timeout=timeout)
    assert response is not None, 'no answer from %s within %g s' % (name, timeout)
    return response


def test_coil_in_limit_without_contact_is_an_answer_not_a_failure(client):
    """Pitch 10 m: turns 10 m apart never meet; success with contact false, and until when."""
    from dragon_msgs.srv import CoilInLimit
    response = _call(client, CoilInLimit, 'coil_in_limit',
                     CoilInLimit.Request(pitch=10.0, head_speed=100.0))
    assert response.success and not response.contact, response.message
    assert 'no contact before the head reaches the spiral centre' in response.message
    assert (response.time, response.bench_a, response.bench_b) == (0.0, 0, 0)
    default = _call(client, CoilInLimit, 'coil_in_limit', CoilInLimit.Request())
    assert default.success and default.contact, default.message


def _bench_polygon(state_positions, k, geometry):
    from shapely.geometry import Polygon
    front, rear = state_positions[k], state_positions[k + 1]
    axis = (front - rear) / np.linalg.norm(front - rear)
    normal = np.array([-axis[1], axis[0]])
    ext = geometry.hole_offset
    half = geometry.width / 2
    p0, p1 = front + ext * axis, rear - ext * axis
    return Polygon([p0 + half * normal, p1 + half * normal, p1 - half * normal,
                    p0 - half * normal])


def test_coil_in_limit_default_is_a_true_first_touch(client):
    from dragon_kinematics.bench import BenchGeometry
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.srv import CoilInLimit
    response = _call(client, CoilInLimit, 'coil_in_limit', CoilInLimit.Request())
    assert response.success, response.message
    assert len(response.state.handles) == 224
    geometry, scenario = BenchGeometry(), coil_in()
    a, b, t = response.bench_a, response.bench_b, response.time
    assert b > a + 1
    # shapely, not SAT: the pair is apart 1e-6 s before and overlapping 1e-6 s after.
    before = scenario.state(np.array([t - 2e-6])).positions[:, 0, :]
    after = scenario.state(np.array([t + 2e-6])).positions[:, 0, :]
    assert not _bench_polygon(before, a, geometry).intersects(_bench_polygon(before, b, geometry))
    assert _bench_polygon(after, a, geometry).intersection(
        _bench_polygon(after, b, geometry)).area > 0.0
    # The state in the response is the state at that time.
    head = response.state.handles[0].position
    np.testing.assert_allclose([head.x, head.y], scenario.state(np.array([t])).positions[0, 0],
                               atol=1e-9)


def test_max_head_speed_default_puts_some_handle_at_two_metres_per_second(client):
    from dragon_kinematics.scenarios import turnaround
    from dragon_msgs.srv import MaxHeadSpeed
    response = _call(client, MaxHeadSpeed, 'max_head_speed', MaxHeadSpeed.Request())
    assert response.success, response.message
    v, k, t = response.head_speed, response.handle_index, response.time
    assert 0.5 < v < 2.0 and 0 < k < 224 and -100.0 <= t <= 100.0
    scenario = turnaround(head_speed=v)
    # Speed of handle k from a 4th-order central difference of its positions (not the core's
    # rigid-link velocities).
    h = 1e-3
    pos = scenario.state(np.array([t - 2 * h, t - h, t + h, t + 2 * h])).positions[k]
    velocity = (pos[0] - 8 * pos[1] + 8 * pos[2] - pos[3]) / (12 * h)
    assert math.isclose(np.linalg.norm(velocity), 2.0, abs_tol=1e-5)
    # No handle exceeds 2 m/s anywhere in the window (dense grid, finite differences).
    times = np.linspace(-100.0, 100.0, 2001)
    lo = scenario.state(times - h).positions
    hi = scenario.state(times + h).positions
    speeds = np.linalg.norm(hi - lo, axis=-1) / (2 * h)
    assert speeds.max() <= 2.0 + 1e-5


def test_plan_turnaround_default_is_the_tangent_s_curve(client):
    from dragon_msgs.srv import PlanTurnaround
    response = _call(client, PlanTurnaround, 'plan_turnaround',
                     PlanTurnaround.Request(population=4, generations=1), timeout=liveness_s(1.2))
    assert response.success, response.message
    arc1, arc2 = response.arcs
    assert math.isclose(arc1.radius, 2 * arc2.radius, rel_tol=1e-9)
    c1, c2 = np.array([arc1.center.x, arc1.center.y]), np.array([arc2.center.x, arc2.center.y])
    # The arcs are tangent: centres R1 + R2 apart (externally tangent circles, an S-curve).
    assert math.isclose(np.linalg.norm(c1 - c2), arc1.radius + arc2.radius, abs_tol=1e-9)
    assert math.isclose(response.total_length, arc1.length + arc2.length, abs_tol=1e-9)
    for arc in (arc1, arc2):
        assert math.isclose(arc.length, arc.radius * abs(arc.sweep_angle), abs_tol=1e-9)
    # The S-curve starts on the coil-in spiral r = b theta where it meets the 4.5 m circle.
    start = c1 + arc1.radius * np.array([math.cos(arc1.start_angle), math.sin(arc1.start_angle)])
    assert math.isclose(np.linalg.norm(start), 4.5, abs_tol=1e-9)
    assert response.collision_free and len(response.best_fitness) >= 1


@pytest.mark.parametrize('name,request_fields,word', [
    ('search_pitch', {'pitch_min': 0.5, 'pitch_max': 0.4}, 'pitch_min'),
    ('search_pitch', {'tolerance': -1.0}, 'tolerance'),
    ('search_pitch', {'pitch_min': math.nan, 'pitch_max': 0.5}, 'pitch_min must be in'),
    ('search_pitch', {'method': 'simulated_annealing'}, 'method'),
    ('plan_turnaround', {'population': 1}, 'population'),
    ('plan_turnaround', {'pitch': math.inf}, 'pitch must be 0 (= 1.7 m) or in [0.05, 10] m'),
    ('coil_in_limit', {'pitch': 5e-324}, 'pitch must be 0 (= 0.55 m) or in [0.05, 10] m'),
    ('coil_in_limit', {'head_speed': -2.0}, 'head_speed'),
    ('max_head_speed', {'t_start': 50.0, 't_end': -50.0}, 't_start'),
    ('max_head_speed', {'speed_limit': math.nan}, 'speed_limit must be'),
])
def test_invalid_requests_are_refused_with_a_reason(client, planner, name, request_fields, word):
    from dragon_msgs import srv
    srv_type = {'search_pitch': srv.SearchPitch, 'plan_turnaround': srv.PlanTurnaround,
                'coil_in_limit': srv.CoilInLimit, 'max_head_speed': srv.MaxHeadSpeed}[name]
    response = _call(client, srv_type, name, srv_type.Request(**request_fields))
    assert not response.success
    assert word in response.message, response.message
    assert planner.popen.poll() is None, planner.output()


def test_a_long_search_blocks_neither_other_services_nor_parameters(client):
    from dragon_msgs.srv import MaxHeadSpeed, SearchPitch
    from rcl_interfaces.srv import GetParameters
    node, executor = client
    slow = node.create_client(SearchPitch, '/dragon/planner/search_pitch')
    assert slow.wait_for_service(timeout_sec=liveness_s(0.3))
    started = time.monotonic()
    # About 3 s of search here (43 certified coil-ins), ten times the two other calls.
    slow_future = slow.call_async(SearchPitch.Request(tolerance=1e-9, method='golden'))
    fast = _call(client, MaxHeadSpeed, 'max_head_speed', MaxHeadSpeed.Request())
    params = _call(client, GetParameters, 'get_parameters',
                   GetParameters.Request(names=['request_timeout_s']))
    answered = time.monotonic() - started
    assert fast.success and params.values[0].double_value == 120.0
    executor.spin_until_future_complete(slow_future, timeout_sec=liveness_s(1.2))
    assert slow_future.done()
    total = time.monotonic() - started
    assert slow_future.result().success, slow_future.result().message
    assert answered < total, 'the other services waited for the search (%.2f s of %.2f s)' % (
        answered, total)


def test_plan_is_latched_for_late_joiners(client):
    from dragon_msgs.msg import TurnaroundPlan
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    node, executor = client
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    plans = []
    node.create_subscription(TurnaroundPlan, '/dragon/planner/plan', plans.append, qos)
    assert wait_for(lambda: plans, liveness_s(0.3), executor), 'no latched plan'
    plan = plans[-1]
    assert len(plan.arcs) == 2 and plan.total_length > 0 and plan.pitch > 0


def test_ga_action_gives_feedback_and_can_be_canceled(client):
    from dragon_msgs.action import OptimizeTurnaround
    from rclpy.action import ActionClient
    node, executor = client
    action = ActionClient(node, OptimizeTurnaround, '/dragon/planner/plan_turnaround_action')
    assert action.wait_for_server(timeout_sec=liveness_s(0.3))
    feedback = []
    # Ratio 20: the chain leaps on that curve, so the GA must search (a feasible requested
    # design is provably optimal and answered without one).
    goal = OptimizeTurnaround.Goal(radius_ratio=20.0, population=3, generations=1000)
    send = action.send_goal_async(goal, feedback_callback=lambda f: feedback.append(f.feedback))
    executor.spin_until_future_complete(send, timeout_sec=liveness_s(0.3))
    handle = send.result()
    assert handle.accepted
    assert wait_for(lambda: len(feedback) >= 2, liveness_s(1.2), executor), \
        'no feedback per generation'
    assert feedback[1].generation > feedback[0].generation
    cancel = handle.cancel_goal_async()
    executor.spin_until_future_complete(cancel, timeout_sec=liveness_s(0.3))
    result = handle.get_result_async()
    executor.spin_until_future_complete(result, timeout_sec=liveness_s(1.0))
    assert result.done()
    assert len(result.result().result.best_fitness) < 1000
    # A goal out of range: accepted, then aborted with the reason in its result (an action's
    # goal response has no field for one).
    from action_msgs.msg import GoalStatus
    refused = action.send_goal_async(OptimizeTurnaround.Goal(population=1))
    executor.spin_until_future_complete(refused, timeout_sec=liveness_s(0.3))
    ended = refused.result().get_result_async()
    executor.spin_until_future_complete(ended, timeout_sec=liveness_s(1.0))
    assert ended.result().status == GoalStatus.STATUS_ABORTED
    assert not ended.result().result.success
    assert 'population' in ended.result().result.message, ended.result().result.message
    action.destroy()
