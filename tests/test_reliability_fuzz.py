"""
Bad input, fuzzed: every service request type and the collision node's frames.

Each node is started once for the module and fuzzed through one client. Every request must be
answered within its time bound (``success: false`` with a reason when it is invalid), no node may
die, and the next valid input must be served correctly, checked against closed forms (head front
handle at (8.8, 0) at t = 0, links 2.86 / 1.65 m) or against shapely distances between the bench
rectangles. Hypothesis runs derandomized with a fixed number of examples, so CI is reproducible.
The number of inputs tried is printed and kept in this run's reliability figures
(reliability_helpers).
"""

import math
import os
import re
import struct
import sys
import time

from graph_helpers import RosProcess, wait_for
from hypothesis import example, given, HealthCheck, Phase, settings
from hypothesis import strategies as st
from liveness import liveness_s
import numpy as np
import pytest
from reliability_helpers import expected_links, HEAD_AT_T0, is_alive, LimitedRosProcess, links_of
from reliability_helpers import N_HANDLES
from reliability_helpers import pose_positions, record_inputs, RosSession

pytestmark = pytest.mark.graph

TRIED = {}
# Liveness bound for one answer of the kinematics node's get_state or get_state_table (s): its
# largest accepted request takes ~0.3 s on the README's machine.
GET_STATE_BOUND_S = liveness_s(0.3)
SPECIAL_FLOATS = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, -1e-300, 5e-324, 1e-300, 1e-9,
                  1e300, sys.float_info.max, -sys.float_info.max]
# Characters a ROS string can carry (no NUL, no lone surrogates).
ROS_TEXT = st.text(alphabet=st.characters(blacklist_categories=('Cs',),
                                          blacklist_characters='\x00'), max_size=40)
WILD_FLOATS = st.one_of(st.sampled_from(SPECIAL_FLOATS), st.floats(),
                        st.floats(min_value=-1e3, max_value=1e3))
# make soak (DRAGON_SOAK=1) runs ten times the examples of make test.
SCALE = 10 if os.environ.get('DRAGON_SOAK') else 1
# The ranges every input is checked against (one table: dragon_kinematics.inputs).
PITCH_RANGE, SPEED_RANGE, TIME_RANGE = (0.05, 10.0), (1e-3, 100.0), (-1e6, 1e6)
FUZZ = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])


def _count(suite):
    TRIED[suite] = TRIED.get(suite, 0) + 1


@pytest.fixture(scope='module', autouse=True)
def _report_counts():
    yield
    record_inputs('fuzz', sum(TRIED.values()))
    for suite, count in sorted(TRIED.items()):
        print('reliability: fuzz %s: %d inputs' % (suite, count))


@pytest.fixture(scope='module')
def session():
    ros = RosSession('fuzz_client')
    yield ros
    ros.close()


# --- kinematics: get_state ---------------------------------------------------------------------


@pytest.fixture(scope='module')
def kinematics(session):
    from dragon_msgs.srv import GetState, GetStateTable
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=5.0')
    client = session.node.create_client(GetState, '/dragon/kinematics/get_state')
    session.table_client = session.node.create_client(GetStateTable,
                                                      '/dragon/kinematics/get_state_table')
    assert client.wait_for_service(timeout_sec=liveness_s(0.3)), proc.output()
    assert session.table_client.wait_for_service(timeout_sec=liveness_s(0.3)), proc.output()
    yield proc, client
    session.node.destroy_client(client)
    session.node.destroy_client(session.table_client)
    proc.stop()


def _get_state_request(scenario, pitch, head_speed, times):
    from dragon_msgs.srv import GetState
    return GetState.Request(scenario=scenario, pitch=float(pitch), head_speed=float(head_speed),
                            times=[float(t) for t in times])


def _check_state(state, time_s=None):
    """Check a successful state: 224 finite handles one link apart, finite velocities."""
    positions = pose_positions(state.handles)
    assert positions.shape == (N_HANDLES, 2)
    assert np.all(np.isfinite(positions))
    np.testing.assert_allclose(links_of(positions), expected_links(), atol=1e-6)
    velocities = np.array([[v.x, v.y] for v in state.velocities])
    assert velocities.shape == (N_HANDLES, 2) and np.all(np.isfinite(velocities))
    speeds = np.asarray(state.speeds)
    assert speeds.shape == (N_HANDLES,) and np.all(speeds >= 0.0)
    assert len(state.segments) == N_HANDLES and set(state.segments) <= {0, 1, 2, 3}
    if time_s is not None:
        assert state.scenario_time == time_s


def _assert_base_coil_in_served(session, client):
    """Check the base coil-in at t = 0 and 10 s: closed-form head and links."""
    response, elapsed = session.call(client, _get_state_request('coil_in', 0.0, 0.0, [0.0, 10.0]),
                                     GET_STATE_BOUND_S)
    assert response is not None, 'no answer to a valid get_state within %g s' % GET_STATE_BOUND_S
    assert response.success, response.message
    head = response.states[0].handles[0].position
    assert math.isclose(head.x, HEAD_AT_T0[0], abs_tol=1e-9) and abs(head.y) < 1e-9
    for state, t in zip(response.states, (0.0, 10.0)):
        _check_state(state, t)
    # After 10 s at 1 m/s the head has moved inwards: r = b * theta with theta < 32 pi.
    head10 = response.states[1].handles[0].position
    assert math.hypot(head10.x, head10.y) < HEAD_AT_T0[0] - 0.1


def _outside(value, bounds, zero_is_default=True):
    """Whether a request field's value is refused: not 0 (the default) and not in ``bounds``."""
    if zero_is_default and value == 0.0:
        return False
    return not bounds[0] <= value <= bounds[1]


# Fewer random examples than before (300), plus the sharp ones: the time limit, one over it.
@settings(FUZZ, max_examples=150 * SCALE)
@example(scenario='coil_in', pitch=5e-324, head_speed=0.0, times=[0.0])     # D1 of #25
@example(scenario='turnaround', pitch=1e-323, head_speed=0.0, times=[])
@example(scenario='coil_in', pitch=0.0, head_speed=5e-324, times=[1.0])
@example(scenario='coil_in', pitch=-0.0, head_speed=-0.0, times=[-0.0, 1e6, -1e6])
@example(scenario='coil_in', pitch=0.0, head_speed=0.0, times=[0.5 * k for k in range(20)])
@example(scenario='turnaround', pitch=0.0, head_speed=0.0, times=[0.0] * 21)
@example(scenario='', pitch=math.nan, head_speed=1.0, times=[])
@given(scenario=st.one_of(st.sampled_from(['', 'coil_in', 'turnaround', 'nope', 'COIL_IN',
                                           'coil_in ', 'turnaround\n']), ROS_TEXT),
       pitch=st.one_of(WILD_FLOATS, st.floats(min_value=0.1, max_value=3.0)),
       head_speed=st.one_of(WILD_FLOATS, st.floats(min_value=0.01, max_value=10.0)),
       times=st.one_of(st.lists(WILD_FLOATS, max_size=6),
                       st.lists(st.floats(min_value=-300.0, max_value=400.0), max_size=12)))
def test_get_state_answers_every_request(session, kinematics, scenario, pitch, head_speed, times):
    proc, client = kinematics
    _count('get_state')
    request = _get_state_request(scenario, pitch, head_speed, times)
    response, elapsed = session.call(client, request, GET_STATE_BOUND_S)
    assert response is not None, 'get_state unanswered after %.1f s: %r' % (elapsed, request)
    assert is_alive(proc), proc.output()
    invalid = (scenario not in ('', 'coil_in', 'turnaround')
               or _outside(pitch, PITCH_RANGE) or _outside(head_speed, SPEED_RANGE)
               or any(_outside(t, TIME_RANGE, zero_is_default=False) for t in times))
    if invalid:
        assert not response.success, 'accepted an invalid request %r' % request
    if not response.success:
        assert response.message and not response.states
        return
    assert response.message == ''
    assert len(response.states) == max(1, len(times))
    for i, state in enumerate(response.states):
        _check_state(state, times[i] if times else None)


@settings(FUZZ, max_examples=60 * SCALE)
@example(pitch=5e-324, head_speed=0.0, times=[0.0])
@example(pitch=0.0, head_speed=0.0, times=[])
@example(pitch=0.0, head_speed=0.0, times=[0.0] * 302)
@example(pitch=sys.float_info.max, head_speed=-sys.float_info.max, times=[math.nan])
@given(pitch=st.one_of(WILD_FLOATS, st.floats(min_value=0.1, max_value=3.0)),
       head_speed=st.one_of(WILD_FLOATS, st.floats(min_value=0.01, max_value=10.0)),
       times=st.one_of(st.lists(WILD_FLOATS, max_size=6),
                       st.lists(st.floats(min_value=-300.0, max_value=400.0), max_size=40)))
def test_get_state_table_answers_every_request(session, kinematics, pitch, head_speed, times):
    """The flat table service: refused with a reason, or a table of links one link apart."""
    from dragon_msgs.srv import GetStateTable
    proc, _ = kinematics
    client = session.table_client
    _count('get_state_table')
    request = GetStateTable.Request(pitch=float(pitch), head_speed=float(head_speed),
                                    times=[float(t) for t in times])
    response, elapsed = session.call(client, request, GET_STATE_BOUND_S)
    assert response is not None, 'get_state_table unanswered after %.1f s' % elapsed
    assert is_alive(proc), proc.output()
    if (not times or len(times) > 301 or _outside(pitch, PITCH_RANGE)
            or _outside(head_speed, SPEED_RANGE)
            or any(_outside(t, TIME_RANGE, zero_is_default=False) for t in times)):
        assert not response.success, 'accepted an invalid request %r' % request
    if not response.success:
        assert response.message and len(response.x) == 0
        return
    x = np.asarray(response.x).reshape(N_HANDLES, len(times))
    y = np.asarray(response.y).reshape(N_HANDLES, len(times))
    for j in range(len(times)):
        positions = np.stack([x[:, j], y[:, j]], axis=1)
        assert np.all(np.isfinite(positions))
        np.testing.assert_allclose(links_of(positions), expected_links(), atol=1e-6)


def test_get_state_too_many_times_is_refused_in_time(session, kinematics):
    from dragon_kinematics.kinematics_node import MAX_TIMES_PER_REQUEST
    proc, client = kinematics
    _count('get_state')
    request = _get_state_request('coil_in', 0.0, 0.0, [0.0] * (MAX_TIMES_PER_REQUEST + 1))
    response, elapsed = session.call(client, request, GET_STATE_BOUND_S)
    assert response is not None and not response.success, elapsed
    assert str(MAX_TIMES_PER_REQUEST) in response.message
    _assert_base_coil_in_served(session, client)


def test_get_state_very_long_scenario_name_is_refused(session, kinematics):
    proc, client = kinematics
    _count('get_state')
    response, elapsed = session.call(client, _get_state_request('c' * 100000, 0.0, 0.0, [0.0]),
                                     GET_STATE_BOUND_S)
    assert response is not None and not response.success and response.message, elapsed
    assert len(response.message) < 10000, 'the refusal echoes the whole input back'
    _assert_base_coil_in_served(session, client)


def test_get_state_largest_allowed_request_is_answered_in_time(session, kinematics):
    """The node accepts up to MAX_TIMES_PER_REQUEST times: such a request must be bounded too."""
    from dragon_kinematics.kinematics_node import MAX_TIMES_PER_REQUEST
    from reliability_helpers import record_figure, rss_kib
    proc, client = kinematics
    _count('get_state')
    rss_before = rss_kib(proc.pid)
    times = np.linspace(0.0, 300.0, MAX_TIMES_PER_REQUEST).tolist()
    response, elapsed = session.call(client, _get_state_request('coil_in', 0.0, 0.0, times),
                                     GET_STATE_BOUND_S)
    rss_after = rss_kib(proc.pid)
    record_figure('get_state with %d times' % MAX_TIMES_PER_REQUEST,
                  'answered: %s after %.1f s, node RSS %s -> %s KiB'
                  % (response is not None, elapsed, rss_before, rss_after))
    if response is None:
        proc.popen.kill()  # it would compute for minutes: do not let it load the next tests
        proc.popen.wait()
    assert response is not None, 'get_state with %d times unanswered after %.1f s' % (
        len(times), elapsed)
    assert is_alive(proc)
    if response.success:
        assert len(response.states) == len(times)
    else:
        assert response.message


def test_state_table_largest_allowed_request_is_answered_in_time(session, kinematics):
    """Up to MAX_TABLE_TIMES times in one table: answered, whole and one link apart."""
    from dragon_kinematics.kinematics_node import MAX_TABLE_TIMES
    from dragon_msgs.srv import GetStateTable
    from reliability_helpers import record_figure
    proc, _ = kinematics
    client = session.node.create_client(GetStateTable, '/dragon/kinematics/get_state_table')
    try:
        assert client.wait_for_service(timeout_sec=GET_STATE_BOUND_S), proc.output()
        _count('get_state_table')
        times = np.linspace(0.0, 300.0, MAX_TABLE_TIMES)
        response, elapsed = session.call(
            client, GetStateTable.Request(times=times.tolist()), GET_STATE_BOUND_S)
    finally:
        session.node.destroy_client(client)
    record_figure('get_state_table with %d times' % MAX_TABLE_TIMES,
                  'answered: %s after %.1f s' % (response is not None, elapsed))
    assert response is not None, 'unanswered after %.1f s' % elapsed
    assert response.success, response.message
    assert is_alive(proc)
    x = np.asarray(response.x).reshape(N_HANDLES, MAX_TABLE_TIMES)
    y = np.asarray(response.y).reshape(N_HANDLES, MAX_TABLE_TIMES)
    for j in (0, MAX_TABLE_TIMES // 2, MAX_TABLE_TIMES - 1):
        np.testing.assert_allclose(links_of(np.stack([x[:, j], y[:, j]], axis=1)),
                                   expected_links(), atol=1e-6)
    assert math.isclose(x[0, 0], HEAD_AT_T0[0], abs_tol=1e-9)


# --- kinematics: set_path ----------------------------------------------------------------------

# A path's check is bounded by path_budget_s (the kinematics node's default); an answer may
# take twice that (the route's own build, the scenario, the transport), as a liveness bound.
PATH_ANSWER_S = liveness_s(2.0 * 1.5)
# make fuzz (DRAGON_FUZZ=1) tries paths of up to 10,000 points, and more of them.
MAX_POINTS = 10000 if os.environ.get('DRAGON_FUZZ') else 600
PATH_EXAMPLES = 300 if os.environ.get('DRAGON_FUZZ') else 24


@st.composite
def fuzzed_paths(draw):
    """Draw an (N, 2) polyline: zigzag, spiral, random walk, hairpin, self-crossing or edges."""
    kind = draw(st.sampled_from(['zigzag', 'spiral', 'walk', 'hairpin', 'crossing', 'edges']))
    n = draw(st.integers(min_value=2, max_value=MAX_POINTS))
    rng = np.random.default_rng(draw(st.integers(min_value=0, max_value=2 ** 32 - 1)))
    i = np.arange(n, dtype=float)
    if kind == 'zigzag':
        leg = draw(st.floats(min_value=0.05, max_value=20.0))
        return np.column_stack((i * leg, (i % 2) * draw(st.floats(0.05, 20.0))))
    if kind == 'spiral':
        theta = np.linspace(0.0, draw(st.floats(0.1, 60.0)), n)
        return np.column_stack(((1.0 + theta) * np.cos(theta), (1.0 + theta) * np.sin(theta)))
    if kind == 'walk':
        return np.cumsum(rng.normal(scale=draw(st.floats(0.01, 10.0)), size=(n, 2)), axis=0)
    if kind == 'hairpin':
        return np.array([(0.0, 0.0), (30.0, 0.0), (0.0, draw(st.floats(0.0, 5.0)))])
    if kind == 'crossing':
        t = np.linspace(0.0, 2.0 * math.pi, max(n, 8))
        return np.column_stack((20.0 * np.sin(t), 10.0 * np.sin(2.0 * t)))    # a figure eight
    return np.array(draw(st.lists(st.tuples(st.sampled_from(SPECIAL_FLOATS),
                                            st.sampled_from(SPECIAL_FLOATS)),
                                  min_size=2, max_size=6)))


@settings(FUZZ, max_examples=PATH_EXAMPLES)
@example(points=np.array([(float(i), float(i % 2)) for i in range(200)]))   # F1 of #30
@example(points=np.array([(0.0, 0.0), (5e-324, 0.0)]))                       # F4 of #30
@example(points=np.column_stack((1e-3 * np.arange(10000.0), np.zeros(10000))))   # 1 mm legs
@given(points=fuzzed_paths())
def test_every_path_is_answered_in_its_budget_and_get_state_answers_meanwhile(
        session, kinematics, points):
    from dragon_client.requests import path_of
    from dragon_msgs.srv import GetState, SetPath
    _count('set_path')
    proc, state_client = kinematics
    client = getattr(session, 'set_path_client', None)
    if client is None:
        client = session.set_path_client = session.node.create_client(
            SetPath, '/dragon/kinematics/set_path')
        assert client.wait_for_service(timeout_sec=liveness_s(0.3)), proc.output()
    started = time.monotonic()
    future = client.call_async(SetPath.Request(path=path_of(points)))
    state, elapsed = session.call(state_client, GetState.Request(times=[0.0]), GET_STATE_BOUND_S)
    assert state is not None and state.success, 'get_state waited on a path (%.3g s)' % elapsed
    session.executor.spin_until_future_complete(
        future, timeout_sec=max(PATH_ANSWER_S - (time.monotonic() - started), 0.0))
    assert future.done(), 'no answer to set_path within %g s (%d points)' % (
        PATH_ANSWER_S, len(points))
    answer = future.result()
    assert answer.success or answer.message, answer
    assert len(answer.message) < 2000, answer.message[:200]
    assert is_alive(proc), proc.output()


def test_get_state_after_fuzz_serves_closed_forms(session, kinematics):
    from geometry_msgs.msg import PoseArray
    proc, client = kinematics
    _assert_base_coil_in_served(session, client)
    # The node also kept playing: its next published frame is a whole chain one link apart.
    frames = []
    sub = session.node.create_subscription(PoseArray, '/dragon/handle_poses', frames.append, 10)
    try:
        assert wait_for(lambda: frames, liveness_s(0.1), session.executor), proc.output()
        positions = pose_positions(frames[-1].poses)
        np.testing.assert_allclose(links_of(positions), expected_links(), atol=1e-6)
    finally:
        session.node.destroy_subscription(sub)
    assert is_alive(proc), proc.output()


# --- collision: malformed frames ---------------------------------------------------------------

FUZZ_NS = '/fuzz'
PROBE_SEC = 1_000_000


def _pose_array(positions, sec, frame_id='dragon'):
    from geometry_msgs.msg import Pose, PoseArray
    msg = PoseArray()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec = int(sec)
    for x, y in np.asarray(positions, dtype=float).reshape(-1, 2).tolist():
        pose = Pose()
        pose.position.x, pose.position.y = x, y
        pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def _serialized(positions, sec, frame_id='dragon'):
    from rclpy.serialization import serialize_message
    return serialize_message(_pose_array(positions, sec, frame_id))


def _bench_polygons(positions, head_length=3.41, body_length=2.20, width=0.30, offset=0.275):
    """Bench k as a shapely rectangle from handle k+1 to handle k, extended by the hole offset."""
    from shapely.geometry import Polygon
    polygons = []
    for k in range(positions.shape[0] - 1):
        front, rear = positions[k], positions[k + 1]
        axis = (front - rear) / np.linalg.norm(front - rear)
        normal = np.array([-axis[1], axis[0]]) * width / 2.0
        a, b = rear - offset * axis, front + offset * axis
        polygons.append(Polygon([a - normal, b - normal, b + normal, a + normal]))
    return polygons


def _shapely_min_distance(positions):
    """Smallest distance (m) between non-adjacent benches, from shapely (0 if any touch)."""
    from shapely.strtree import STRtree
    polygons = _bench_polygons(positions)
    tree = STRtree(polygons)
    best = math.inf
    for a, polygon in enumerate(polygons):
        for b in tree.query(polygon.buffer(best if math.isfinite(best) else 1.0)):
            if abs(int(b) - a) >= 2:
                best = min(best, polygon.distance(polygons[int(b)]))
    return best


@pytest.fixture(scope='module')
def good_frames():
    """Chains of the base coil-in at a few times (from the kinematics core), all clear."""
    from dragon_kinematics.scenarios import coil_in
    return coil_in().state(np.array([0.0, 100.0, 250.0])).positions.transpose(1, 0, 2)


@pytest.fixture(scope='module')
def collision(session):
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    proc = RosProcess('dragon_collision', 'collision_node', namespace=FUZZ_NS)
    contacts = {}
    session.node.create_subscription(
        ContactArray, FUZZ_NS + '/contacts',
        lambda msg: contacts.setdefault(msg.header.stamp.sec, msg), 100)
    pub = session.node.create_publisher(PoseArray, FUZZ_NS + '/handle_poses', 10)
    assert wait_for(lambda: pub.get_subscription_count() > 0, liveness_s(0.3), session.executor), \
        proc.output()
    state = {'probe': PROBE_SEC, 'published': 0, 'must_skip': set()}
    yield proc, pub, contacts, state
    proc.stop()


def _probe(session, collision, positions, timeout=None):
    """Publish a good frame with a fresh stamp and return its ContactArray (None if none came)."""
    proc, pub, contacts, state = collision
    state['probe'] += 1
    sec = state['probe']
    pub.publish(_serialized(positions, sec))
    timeout = liveness_s(0.1) if timeout is None else timeout
    wait_for(lambda: sec in contacts, timeout, session.executor, period=0.005)
    return contacts.get(sec)


@st.composite
def malformed_frames(draw):
    """(kind, serialized bytes, whether the node must skip it); stamps are filled in later."""
    kind = draw(st.sampled_from(['count', 'nan', 'duplicate', 'huge', 'garbage', 'truncated',
                                 'bitflip', 'sequence_length', 'frame_id']))
    base = draw(st.integers(0, 2))
    return kind, base, draw(st.randoms(use_true_random=False))


def _build(kind, positions, rng, sec):
    """Serialize one malformed frame; return (bytes, must be skipped)."""
    good = _serialized(positions, sec)
    if kind == 'count':
        n = rng.choice([0, 1, 2, 100, 223, 225, 448, rng.randrange(0, 600)])
        n = n if n != N_HANDLES else 0
        rows = np.resize(positions, (n, 2)) if n else np.zeros((0, 2))
        return _serialized(rows, sec), True
    if kind == 'nan':
        bad = positions.copy()
        for _ in range(rng.randrange(1, 5)):
            bad[rng.randrange(N_HANDLES), rng.randrange(2)] = rng.choice(
                [math.nan, math.inf, -math.inf])
        return _serialized(bad, sec), True
    if kind == 'duplicate':
        bad = positions.copy()
        if rng.random() < 0.3:
            bad[:] = bad[rng.randrange(N_HANDLES)]
        else:
            k = rng.randrange(N_HANDLES - 1)
            bad[k + 1] = bad[k]
        return _serialized(bad, sec), True
    if kind == 'huge':
        np.seterr(over='ignore')
        scale = 10.0 ** rng.uniform(13, 308)
        if rng.random() < 0.5:
            return _serialized(positions + scale * rng.choice([1.0, -1.0]), sec), None
        return _serialized(positions * scale, sec), True
    if kind == 'garbage':
        # At least one byte: an empty sample is a transport case of its own (test below).
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 2000)))
        if rng.random() < 0.5:  # a valid encapsulation header, garbage behind it
            data = good[:4] + data
        return data, None
    if kind == 'truncated':
        return good[:rng.randrange(0, len(good))], True
    if kind == 'bitflip':
        data = bytearray(good)
        for _ in range(rng.randrange(1, 8)):
            i = rng.randrange(4, len(data))
            data[i] ^= 1 << rng.randrange(8)
        return bytes(data), None
    if kind == 'sequence_length':
        # The pose count (after the 12-byte header and the 7-byte 'dragon' string, padded)
        # claims far more poses than the message holds.
        data = bytearray(good)
        offset = 4 + 12 + 7
        offset += (-offset + 4) % 4
        struct.pack_into('<I', data, offset, rng.choice([N_HANDLES + 1, 2**31, 2**32 - 1]))
        return bytes(data), True
    # frame_id: an empty, very long or non-ASCII frame id on a valid frame is fine.
    frame_id = rng.choice(['', 'x' * 10000, 'drägon/框架', ' '])
    return _serialized(positions, sec, frame_id), False


@settings(FUZZ, max_examples=600 * SCALE)
@given(frame=malformed_frames())
def test_collision_survives_malformed_frames(session, collision, good_frames, frame):
    proc, pub, contacts, state = collision
    kind, base, rng = frame
    _count('collision_frames')
    state['published'] += 1
    sec = state['published']
    data, must_skip = _build(kind, good_frames[base], rng, sec)
    pub.publish(data)
    if must_skip:
        state['must_skip'].add(sec)
    # Pace the frames so that the keep-last-1 subscription takes (nearly) each of them.
    session.spin_for(0.002)
    if sec % 50 == 0:
        assert is_alive(proc), proc.output()
        assert _probe(session, collision, good_frames[1]) is not None, proc.output()


@settings(FUZZ, max_examples=60 * SCALE)
@given(angle=st.floats(min_value=-math.pi, max_value=math.pi),
       shift=st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), base=st.integers(0, 2))
def test_collision_moved_frames_give_the_same_clearance(session, collision, good_frames,
                                                        angle, shift, base):
    _count('collision_frames')
    proc, pub, contacts, state = collision
    reference = state.setdefault('reference', {})
    if base not in reference:
        reference[base] = _probe(session, collision, good_frames[base]).min_clearance
    c, s = math.cos(angle), math.sin(angle)
    moved = good_frames[base] @ np.array([[c, s], [-s, c]]) + np.array(shift)
    result = _probe(session, collision, moved)
    assert result is not None, 'a rotated and shifted good frame was not checked'
    tolerance = 1e-9 + 1e-12 * max(abs(x) for x in shift)
    assert abs(result.min_clearance - reference[base]) <= tolerance
    assert not result.contacts


@settings(FUZZ, max_examples=150 * SCALE)
@given(data=st.binary(min_size=1, max_size=3000), cut=st.integers(0, 30000),
       mode=st.sampled_from(['garbage', 'truncated', 'header_only']))
def test_collision_survives_malformed_states(session, collision, good_frames, data, cut, mode):
    """Garbage on dragon_state (the node reads only its stamp and scenario time) harms nothing."""
    from dragon_msgs.msg import DragonState
    from rclpy.serialization import serialize_message
    proc, pub, contacts, state = collision
    _count('collision_states')
    if 'state_pub' not in state:
        state['state_pub'] = session.node.create_publisher(DragonState, FUZZ_NS + '/dragon_state',
                                                           10)
        wait_for(lambda: state['state_pub'].get_subscription_count() > 0, liveness_s(0.1),
                 session.executor)
    if mode == 'garbage':
        payload = data
    else:
        msg = DragonState()
        msg.header.stamp.sec = 3
        msg.scenario_time = 1.5
        full = serialize_message(msg) if mode == 'header_only' else serialize_message(
            _state_msg(good_frames[0], 3, 1.5))
        payload = full[:max(1, cut % len(full))]
    state['state_pub'].publish(payload)
    session.spin_for(0.002)
    if TRIED['collision_states'] % 50 == 0:
        assert is_alive(proc), proc.output()


def _state_msg(positions, sec, scenario_time):
    from dragon_msgs.msg import DragonState
    from geometry_msgs.msg import Pose, Vector3
    msg = DragonState()
    msg.header.stamp.sec = sec
    msg.header.frame_id = 'dragon'
    msg.scenario_time = scenario_time
    for x, y in positions.tolist():
        pose = Pose()
        pose.position.x, pose.position.y, pose.orientation.w = x, y, 1.0
        msg.handles.append(pose)
        msg.velocities.append(Vector3())
    msg.speeds = [1.0] * positions.shape[0]
    msg.segments = [0] * positions.shape[0]
    return msg


def test_collision_attaches_the_scenario_time_of_a_frame(session, collision, good_frames):
    """After the state fuzz, a valid state then its frame: contacts carry that state's time."""
    from rclpy.serialization import serialize_message
    proc, pub, contacts, state = collision
    assert 'state_pub' in state
    sec = state['probe'] + 1
    state['state_pub'].publish(serialize_message(_state_msg(good_frames[1], sec, 123.25)))
    session.spin_for(0.2)
    result = _probe(session, collision, good_frames[1])
    assert result is not None and result.header.stamp.sec == sec, proc.output()
    assert result.scenario_time == 123.25
    assert is_alive(proc), proc.output()


def test_collision_resumes_after_an_empty_sample(session, collision, good_frames):
    """
    A zero-byte sample never reaches the node, and holds back the frames behind it.

    Seen with Fast DDS: the reliable stream to another process stalls until the empty sample
    has left the publisher's history (depth 10), so about ten frames behind it are lost. The
    node must then check frames normally again.
    """
    from reliability_helpers import record_figure
    proc, pub, contacts, state = collision
    _count('collision_frames')
    pub.publish(b'')
    for attempt in range(1, 41):
        if _probe(session, collision, good_frames[1], timeout=0.25) is not None:
            break
    else:
        pytest.fail('no frame was checked in 40 frames after an empty sample:\n' + proc.output())
    record_figure('collision: frames published until one is checked after an empty sample',
                  attempt)
    assert is_alive(proc), proc.output()


def test_collision_after_fuzz_checks_the_next_good_frame(session, collision, good_frames):
    proc, pub, contacts, state = collision
    assert is_alive(proc), proc.output()
    result = _probe(session, collision, good_frames[1])
    assert result is not None, proc.output()
    assert result.contacts == [] and result.pairs_checked > 0
    # Independent reference: shapely distances between the bench rectangles.
    assert math.isclose(result.min_clearance, _shapely_min_distance(good_frames[1]),
                        abs_tol=1e-9)
    skipped_but_checked = sorted(state['must_skip'] & set(contacts))
    assert not skipped_but_checked, 'malformed frames were checked: %s' % skipped_but_checked[:10]
    # The throttled warning carries the running count; wait out the throttle to read it now.
    time.sleep(5.2)
    pub.publish(b'\x00\x01\x00\x00garbage')
    wait_for(lambda: False, 1.0, session.executor)
    counts = [int(n) for n in re.findall(r'skipped a bad frame \((\d+) so far\)', proc.output())]
    assert counts, proc.output()
    print('reliability: collision node counted %d bad frames of %d malformed published'
          % (max(counts), state['published'] + 1))
    assert max(counts) >= len(state['must_skip']) * 0.5, 'most malformed frames never reached it'
    assert is_alive(proc), proc.output()


# --- planner: every service and the action ---------------------------------------------------

PLANNER_TIMEOUT_S = 1.0
# A request must be answered within request_timeout_s plus this (start-up of a computation,
# polling of the deadline, transport on a loaded 2-core machine).
PLANNER_SLACK_S = liveness_s(0.05)
PLANNER_BOUND_S = PLANNER_TIMEOUT_S + PLANNER_SLACK_S
UINT32 = st.one_of(st.sampled_from([0, 1, 2, 3, 2**31, 2**32 - 1]), st.integers(0, 2**32 - 1),
                   st.integers(0, 50))
PLANNER_FUZZ = settings(FUZZ, phases=[Phase.explicit, Phase.generate])


class Planner:
    """
    The planner under fuzz (small request_timeout_s, address space limited), restartable.

    After a request went unanswered the node is busy for an unknown time: the next test gets a
    fresh process instead of one still computing (each failure stays in its own test).
    """

    def __init__(self, session):
        self.session = session
        self.proc = None
        self.clients = {}
        self.restarts = 0

    def start(self, timeout_s=PLANNER_TIMEOUT_S):
        from dragon_msgs.srv import CoilInLimit, FirstContact, MaxHeadSpeed, PathHeadSpeed
        from dragon_msgs.srv import PlanTurnaround, SearchPitch
        # A fresh namespace per process: a killed planner's services linger in discovery for
        # a while, and a request sent to them is lost.
        self.namespace = '/fuzz_planner%d' % self.restarts
        self.proc = LimitedRosProcess(
            'dragon_planner', 'planner_node', '-p', 'request_timeout_s:=%r' % timeout_s,
            '-p', 'ga_population:=8', '-p', 'ga_generations:=3', namespace=self.namespace)
        self.suspect = False
        for client in self.clients.values():
            self.session.node.destroy_client(client)
        self.clients = {}
        for name, srv in (('search_pitch', SearchPitch), ('plan_turnaround', PlanTurnaround),
                          ('coil_in_limit', CoilInLimit), ('max_head_speed', MaxHeadSpeed),
                          ('first_contact', FirstContact), ('path_head_speed', PathHeadSpeed)):
            self.clients[name] = self.session.node.create_client(
                srv, '%s/planner/%s' % (self.namespace, name))
        deadline = time.monotonic() + liveness_s(1.0)
        for client in self.clients.values():
            while not client.wait_for_service(timeout_sec=0.2):
                # A planner that cannot start fails the test at once, not after the bound.
                assert is_alive(self.proc) and time.monotonic() < deadline, \
                    'the planner did not start:\n' + self.proc.output()[-3000:]
        # Seen: a request sent the moment the service is discovered can go unanswered (the
        # reply path is not matched yet); let discovery settle first.
        self.session.spin_for(1.0)

    def healthy(self):
        """Return the process, restarted first if the last test left it dead or busy."""
        if self.proc is None:
            self.start()
        elif self.suspect or not is_alive(self.proc):
            self.restart()
        return self.proc

    def restart(self, timeout_s=PLANNER_TIMEOUT_S):
        """Kill the planner (it may be computing) and start a fresh one."""
        self.proc.popen.kill()
        self.proc.popen.wait()
        self.restarts += 1
        self.start(timeout_s)

    def call(self, name, request, bound=PLANNER_BOUND_S):
        _count('planner_' + name)
        response, elapsed = self.session.call(self.clients[name], request, bound)
        if response is None:
            self.suspect = True
        return response, elapsed

    def stop(self):
        if self.proc is not None:
            self.proc.stop()


@pytest.fixture(scope='module')
def planner(session):
    holder = Planner(session)
    yield holder
    holder.stop()


def _out_of_range(**fields):
    """Whether a field is neither 0 (the default) nor in its range of the table (inputs)."""
    from dragon_kinematics import inputs
    table = {'pitch': inputs.PITCH, 'radius': inputs.TURNAROUND_RADIUS,
             'ratio': inputs.RADIUS_RATIO, 'head_speed': inputs.HEAD_SPEED,
             'limit': inputs.SPEED_LIMIT, 'tolerance': inputs.PITCH_TOLERANCE,
             'population': inputs.GA_POPULATION, 'generations': inputs.GA_GENERATIONS}
    return any(value != 0 and not table[name].low <= value <= table[name].high
               for name, value in fields.items())


def _answered(planner, name, request, response, elapsed):
    assert response is not None, '%s unanswered after %.1f s (bound %g s): %r' % (
        name, elapsed, PLANNER_BOUND_S, request)
    assert is_alive(planner.proc), planner.proc.output()[-3000:]
    if not response.success:
        assert response.message, 'refused without a reason: %r' % request


@settings(PLANNER_FUZZ, max_examples=30 * SCALE)
@example(pitch_min=5e-324, pitch_max=0.5, tolerance=0.0, radius=0.0, method='')
@example(pitch_min=0.0, pitch_max=0.0, tolerance=0.0, radius=100.0, method='')   # D10
@example(pitch_min=-0.0, pitch_max=1e-323, tolerance=5e-324, radius=-0.0, method='golden')
@given(pitch_min=WILD_FLOATS, pitch_max=WILD_FLOATS,
       tolerance=st.one_of(WILD_FLOATS, st.floats(1e-6, 0.1)), radius=WILD_FLOATS,
       method=st.one_of(st.sampled_from(['', 'illinois', 'improved_golden', 'golden',
                                         'bisection', 'nope']), ROS_TEXT))
def test_search_pitch_answers_every_request(session, planner, pitch_min, pitch_max, tolerance,
                                            radius, method):
    from dragon_msgs.srv import SearchPitch
    planner.healthy()
    request = SearchPitch.Request(pitch_min=pitch_min, pitch_max=pitch_max, tolerance=tolerance,
                                  turnaround_radius=radius, method=method)
    response, elapsed = planner.call('search_pitch', request)
    _answered(planner, 'search_pitch', request, response, elapsed)
    if _out_of_range(tolerance=tolerance, radius=radius) or (
            (pitch_min, pitch_max) != (0.0, 0.0)
            and not (0.05 <= pitch_min <= 10.0 and 0.05 <= pitch_max <= 10.0)) or (
            (pitch_min, pitch_max) != (0.0, 0.0) and not pitch_min < pitch_max) or (
            method not in ('', 'illinois', 'improved_golden', 'golden', 'bisection')):
        assert not response.success, 'accepted an invalid request %r' % request
    if response.success:
        low, high = (0.30, 0.55) if (pitch_min, pitch_max) == (0.0, 0.0) else (pitch_min,
                                                                               pitch_max)
        assert low <= response.pitch <= high
        assert len(response.history_lower) == len(response.history_upper)
        assert all(a <= b for a, b in zip(response.history_lower, response.history_upper))


def _check_arcs(arcs, total_length):
    """Two arcs, each length = radius * |sweep|, meeting tangentially; lengths add up."""
    assert len(arcs) == 2
    for arc in arcs:
        assert arc.radius > 0.0
        assert math.isclose(arc.length, arc.radius * abs(arc.sweep_angle), rel_tol=1e-9)
    assert math.isclose(total_length, arcs[0].length + arcs[1].length, rel_tol=1e-9)
    first, second = arcs
    end_angle = first.start_angle + first.sweep_angle
    # Work in units of the arcs' radii: a huge (but finite) plan must not overflow the check.
    scale = max(first.radius, second.radius)
    end = np.array([first.center.x, first.center.y]) / scale + (
        first.radius / scale) * np.array([math.cos(end_angle), math.sin(end_angle)])
    start = np.array([second.center.x, second.center.y]) / scale + (
        second.radius / scale) * np.array([math.cos(second.start_angle),
                                           math.sin(second.start_angle)])
    assert np.linalg.norm(end - start) < 1e-6
    # Tangent continuity: the junction lies on the line through both centres.
    to_first = np.array([first.center.x, first.center.y]) / scale - end
    to_second = np.array([second.center.x, second.center.y]) / scale - end
    cross = to_first[0] * to_second[1] - to_first[1] * to_second[0]
    assert abs(cross) <= 1e-6


@settings(PLANNER_FUZZ, max_examples=30 * SCALE)
@example(pitch=0.0, radius=0.0, ratio=0.0, population=2, generations=0, seed=0)     # D4
@example(pitch=0.0, radius=0.0, ratio=20.0, population=0, generations=0, seed=0)    # D10
@example(pitch=0.0, radius=0.0, ratio=0.05, population=0, generations=0, seed=0)
@example(pitch=5e-324, radius=5e-324, ratio=5e-324, population=0, generations=0, seed=0)
@given(pitch=st.one_of(WILD_FLOATS, st.floats(1.0, 3.0)),
       radius=st.one_of(WILD_FLOATS, st.floats(3.0, 6.0)),
       ratio=st.one_of(WILD_FLOATS, st.floats(0.5, 4.0)), population=UINT32,
       generations=UINT32, seed=UINT32)
def test_plan_turnaround_answers_every_request(session, planner, pitch, radius, ratio,
                                               population, generations, seed):
    from dragon_msgs.srv import PlanTurnaround
    planner.healthy()
    request = PlanTurnaround.Request(pitch=pitch, turnaround_radius=radius, radius_ratio=ratio,
                                     population=population, generations=generations, seed=seed)
    response, elapsed = planner.call('plan_turnaround', request)
    _answered(planner, 'plan_turnaround', request, response, elapsed)
    if _out_of_range(pitch=pitch, radius=radius, ratio=ratio, population=population,
                     generations=generations):
        assert not response.success, 'accepted an invalid request %r' % request
    if response.success:
        _check_arcs(response.arcs, response.total_length)
        assert all(math.isfinite(f) for f in response.best_fitness)


@settings(PLANNER_FUZZ, max_examples=30 * SCALE)
@example(pitch=5e-324, head_speed=0.0)
@example(pitch=0.0, head_speed=5e-324)
@given(pitch=st.one_of(WILD_FLOATS, st.floats(0.3, 2.0)),
       head_speed=st.one_of(WILD_FLOATS, st.floats(0.1, 10.0)))
def test_coil_in_limit_answers_every_request(session, planner, pitch, head_speed):
    from dragon_msgs.srv import CoilInLimit
    planner.healthy()
    request = CoilInLimit.Request(pitch=pitch, head_speed=head_speed)
    response, elapsed = planner.call('coil_in_limit', request)
    _answered(planner, 'coil_in_limit', request, response, elapsed)
    if _out_of_range(pitch=pitch, head_speed=head_speed):
        assert not response.success, 'accepted an invalid request %r' % request
    if response.success:
        assert response.bench_b >= response.bench_a + 2 and response.time >= 0.0
        _check_state(response.state)


@settings(PLANNER_FUZZ, max_examples=30 * SCALE)
@example(pitch=0.0, radius=0.0, limit=1000.0, window=(0.0, 0.0))                    # D3
@example(pitch=0.0, radius=0.0, limit=5e-324, window=(-1e6, 1e6))
@given(pitch=st.one_of(WILD_FLOATS, st.floats(1.0, 3.0)),
       radius=st.one_of(WILD_FLOATS, st.floats(3.0, 6.0)),
       limit=st.one_of(WILD_FLOATS, st.floats(0.5, 5.0)),
       window=st.one_of(st.tuples(WILD_FLOATS, WILD_FLOATS),
                        st.tuples(st.floats(-200.0, 0.0), st.floats(0.0, 200.0))))
def test_max_head_speed_answers_every_request(session, planner, pitch, radius, limit, window):
    from dragon_msgs.srv import MaxHeadSpeed
    planner.healthy()
    t_start, t_end = window
    request = MaxHeadSpeed.Request(pitch=pitch, turnaround_radius=radius, speed_limit=limit,
                                   t_start=t_start, t_end=t_end)
    response, elapsed = planner.call('max_head_speed', request)
    _answered(planner, 'max_head_speed', request, response, elapsed)
    if _out_of_range(pitch=pitch, radius=radius, limit=limit) or (
            (t_start, t_end) != (0.0, 0.0) and not (-1e6 <= t_start < t_end <= 1e6
                                                    and t_end - t_start <= 2000.0)) or (
            (t_start, t_end) != (0.0, 0.0) and not t_start < t_end):
        assert not response.success, 'accepted an invalid request %r' % request
    if response.success:
        assert math.isfinite(response.head_speed) and response.head_speed > 0.0
        assert response.handle_index < N_HANDLES
        if (t_start, t_end) != (0.0, 0.0):
            assert t_start - 1e-6 <= response.time <= t_end + 1e-6


@settings(PLANNER_FUZZ, max_examples=30 * SCALE)
@example(pitch=0.0, radius=0.0, ratio=0.0, population=2, generations=0, seed=0)     # D4
@example(pitch=0.0, radius=0.0, ratio=20.0, population=0, generations=0, seed=0)
@given(pitch=st.one_of(WILD_FLOATS, st.floats(1.0, 3.0)),
       radius=st.one_of(WILD_FLOATS, st.floats(3.0, 6.0)),
       ratio=st.one_of(WILD_FLOATS, st.floats(0.5, 4.0)), population=UINT32,
       generations=UINT32, seed=UINT32)
def test_turnaround_action_answers_every_goal(session, planner, pitch, radius, ratio,
                                              population, generations, seed):
    from action_msgs.msg import GoalStatus
    from dragon_msgs.action import OptimizeTurnaround
    from rclpy.action import ActionClient
    planner.healthy()
    _count('planner_action')
    client = ActionClient(session.node, OptimizeTurnaround,
                          planner.namespace + '/planner/plan_turnaround_action')
    try:
        assert client.wait_for_server(timeout_sec=liveness_s(0.3)), planner.proc.output()
        goal = OptimizeTurnaround.Goal(pitch=pitch, turnaround_radius=radius, radius_ratio=ratio,
                                       population=population, generations=generations,
                                       seed=seed)
        sent = client.send_goal_async(goal)
        session.executor.spin_until_future_complete(sent, timeout_sec=PLANNER_BOUND_S)
        if not sent.done():
            planner.suspect = True
        assert sent.done(), 'goal neither accepted nor rejected: %r' % goal
        handle = sent.result()
        # Every goal is accepted while the planner runs; an invalid one is aborted at once with
        # the reason in its result (an action's goal response has no field for one).
        invalid = _out_of_range(pitch=pitch, radius=radius, ratio=ratio, population=population,
                                generations=generations)
        assert handle.accepted, 'rejected a goal while running: %r' % goal
        result = handle.get_result_async()
        session.executor.spin_until_future_complete(result, timeout_sec=PLANNER_BOUND_S)
        if not result.done():
            planner.suspect = True
        assert result.done(), 'no result within %g s: %r' % (PLANNER_BOUND_S, goal)
        outcome = result.result()
        assert outcome.status in (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_ABORTED,
                                  GoalStatus.STATUS_CANCELED)
        if invalid:
            assert outcome.status == GoalStatus.STATUS_ABORTED, 'ran an invalid goal %r' % goal
            assert not outcome.result.success and outcome.result.message
        if outcome.status == GoalStatus.STATUS_SUCCEEDED:
            _check_arcs(outcome.result.arcs, outcome.result.total_length)
        else:
            assert outcome.result.message
    finally:
        client.destroy()


def test_search_pitch_very_long_method_name_is_refused(session, planner):
    from dragon_msgs.srv import SearchPitch
    planner.healthy()
    response, elapsed = planner.call('search_pitch', SearchPitch.Request(method='m' * 100000))
    _answered(planner, 'search_pitch', None, response, elapsed)
    assert not response.success
    assert len(response.message) < 10000, 'the refusal echoes the whole input back'


def test_planner_heavy_valid_requests_are_bounded(session, planner):
    """Valid but expensive requests must end within request_timeout_s (plus slack) too."""
    from dragon_msgs.srv import CoilInLimit, MaxHeadSpeed, PlanTurnaround, SearchPitch
    heavy = [
        ('plan_turnaround', PlanTurnaround.Request(population=5000, generations=2**32 - 1)),
        ('search_pitch', SearchPitch.Request(tolerance=1e-15)),
        ('coil_in_limit', CoilInLimit.Request(head_speed=1e-300)),
        ('max_head_speed', MaxHeadSpeed.Request(t_start=-1e6, t_end=1e6)),
    ]
    slow = []
    for name, request in heavy:
        planner.healthy()
        response, elapsed = planner.call(name, request)
        if response is None:
            slow.append('%s unanswered after %.1f s: %r' % (name, elapsed, request))
        elif not is_alive(planner.proc):
            slow.append('%s killed the planner' % name)
    assert not slow, slow


def test_planner_after_fuzz_serves_scaling_laws(session, planner):
    """
    Valid requests are served with answers that obey exact scaling laws.

    First contact while coiling in happens at a head travel that does not depend on the head
    speed: t(2 m/s) = t(1 m/s) / 2, same pair. The largest head speed is proportional to the
    speed limit: v(limit 2) = 2 v(limit 1), same handle (the fastest moment is on the S-curve,
    inside the default window at both speeds).
    """
    from dragon_msgs.srv import CoilInLimit, MaxHeadSpeed
    planner.healthy()
    # The contest's own questions take about a second each: give them a real time bound.
    planner.restart(timeout_s=60.0)
    one, _ = planner.call('coil_in_limit', CoilInLimit.Request(head_speed=1.0), 60.0)
    two, _ = planner.call('coil_in_limit', CoilInLimit.Request(head_speed=2.0), 60.0)
    assert one is not None and two is not None and one.success and two.success
    assert (one.bench_a, one.bench_b) == (two.bench_a, two.bench_b)
    assert math.isclose(two.time, one.time / 2.0, abs_tol=2e-6)
    _check_state(one.state)
    head = one.state.handles[0].position
    theta = math.hypot(head.x, head.y) / (0.55 / (2.0 * math.pi))
    gap = (math.atan2(head.y, head.x) - theta) % (2.0 * math.pi)
    assert min(gap, 2.0 * math.pi - gap) < 1e-6, 'the head left the base spiral'
    v1, _ = planner.call('max_head_speed', MaxHeadSpeed.Request(speed_limit=1.0), 60.0)
    v2, _ = planner.call('max_head_speed', MaxHeadSpeed.Request(speed_limit=2.0), 60.0)
    assert v1 is not None and v2 is not None and v1.success and v2.success
    assert math.isclose(v2.head_speed, 2.0 * v1.head_speed, rel_tol=1e-6)
    assert v1.handle_index == v2.handle_index
    assert is_alive(planner.proc), planner.proc.output()[-3000:]
    print('reliability: planner restarted %d times during the fuzz' % planner.restarts)


# --- parameters of every node ------------------------------------------------------------------

PARAMETER_VALUES = st.one_of(
    st.sampled_from(SPECIAL_FLOATS), st.floats(), st.integers(-2**63, 2**63 - 1),
    st.sampled_from([0, -1, 1, 2**31, -2**63]), st.booleans(), ROS_TEXT,
    st.sampled_from(['', 'x' * 100000, 'coil_in', 'turnaround', 'best_effort']),
    st.lists(ROS_TEXT, max_size=5), st.lists(st.floats(allow_nan=True), max_size=5))


def _parameter_names(session, node_path):
    from rcl_interfaces.srv import ListParameters
    client = session.node.create_client(ListParameters, node_path + '/list_parameters')
    try:
        assert client.wait_for_service(timeout_sec=liveness_s(0.3))
        response, _ = session.call(client, ListParameters.Request(), liveness_s(0.3),
                                   resend_s=2.0)
    finally:
        session.node.destroy_client(client)
    assert response is not None
    return sorted(response.result.names)


@settings(FUZZ, max_examples=80 * SCALE)
@given(data=st.data())
def test_every_parameter_of_kinematics_and_collision_takes_any_value(
        session, kinematics, collision, data):
    """A set of any parameter to any value is answered, applied or refused with a reason."""
    from rclpy.parameter import Parameter
    from reliability_helpers import set_parameters
    names = session.__dict__.setdefault('parameter_names', {})
    for path in ('/dragon/kinematics', FUZZ_NS + '/collision'):
        if path not in names:
            names[path] = _parameter_names(session, path)
    path = data.draw(st.sampled_from(sorted(names)))
    name = data.draw(st.one_of(st.sampled_from(names[path]), ROS_TEXT.filter(bool)))
    value = data.draw(PARAMETER_VALUES)
    _count('parameters')
    try:
        parameter = Parameter(name, value=value)
    except (TypeError, ValueError):   # a value no parameter can hold (mixed list): not sendable
        return
    results = set_parameters(session, path, [parameter], timeout=liveness_s(0.1))
    proc = kinematics[0] if path.endswith('kinematics') else collision[0]
    assert results is not None, 'set_parameters of %s unanswered: %r' % (name, value)
    assert is_alive(proc), proc.output()
    assert results[0].successful or results[0].reason, (name, value)
    if results[0].successful:   # put it back: the later tests need the node as it was
        session.parameters_changed = True


def test_kinematics_after_the_parameter_fuzz_plays_the_base_coil_in(session, kinematics):
    """Whatever the fuzz set, restoring the playback keeps serving closed-form states."""
    from rclpy.parameter import Parameter
    from reliability_helpers import set_parameters
    proc, client = kinematics
    results = set_parameters(session, '/dragon/kinematics', [
        Parameter('scenario', value='coil_in'), Parameter('t_start', value=0.0),
        Parameter('t_end', value=0.0), Parameter('time_scale', value=1.0),
        Parameter('publish_rate_hz', value=5.0), Parameter('loop', value=False),
        Parameter('frame_id', value='dragon')])
    assert results is not None and all(r.successful for r in results), results
    _assert_base_coil_in_served(session, client)
    assert is_alive(proc), proc.output()


# --- a path of your own: kinematics' set_path, the planner's first_contact and path_head_speed --

COORDS = st.one_of(st.sampled_from(SPECIAL_FLOATS), st.floats(min_value=-50.0, max_value=50.0),
                   st.floats(min_value=-2e6, max_value=2e6))
POINTS = st.lists(st.tuples(COORDS, COORDS), max_size=6)
PIECES = st.lists(st.fixed_dictionaries({
    'kind': st.integers(min_value=0, max_value=255), 'start': st.tuples(COORDS, COORDS),
    'end': st.tuples(COORDS, COORDS), 'center': st.tuples(COORDS, COORDS),
    'radius': WILD_FLOATS, 'start_angle': WILD_FLOATS, 'sweep_angle': WILD_FLOATS,
    'pitch': WILD_FLOATS, 'theta_start': WILD_FLOATS, 'theta_end': WILD_FLOATS}), max_size=3)


def _path_fields(points, pieces):
    """Return (nav_msgs/Path, PathPiece list) of the drawn points and piece dicts."""
    from dragon_client.requests import path_of
    from dragon_msgs.msg import PathPiece
    from geometry_msgs.msg import Point
    path = path_of(np.array(points, dtype=float).reshape(-1, 2))
    msgs = []
    for piece in pieces:
        fields = dict(piece)
        for key in ('start', 'end', 'center'):
            fields[key] = Point(x=fields[key][0], y=fields[key][1])
        msgs.append(PathPiece(**fields))
    return path, msgs


def _surely_bad(points, pieces):
    """Whether the path cannot be valid: a non-finite point, too few points, a bad piece kind."""
    if points:
        finite = all(math.isfinite(v) for p in points for v in p)
        return not finite or len(set(points)) < 2
    return not pieces or any(p['kind'] > 2 for p in pieces)


@pytest.fixture(scope='module')
def path_player(session):
    from dragon_msgs.srv import SetPath
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=5.0',
                      namespace='/fuzz_path')
    client = session.node.create_client(SetPath, '/fuzz_path/kinematics/set_path')
    assert client.wait_for_service(timeout_sec=liveness_s(0.3)), proc.output()
    yield proc, client
    session.node.destroy_client(client)
    proc.stop()


@settings(FUZZ, max_examples=40 * SCALE)
@example(points=[(0.0, 0.0), (math.nan, 1.0)], pieces=[], head_speed=0.0)
@example(points=[(1.0, 1.0)] * 3, pieces=[], head_speed=0.0)
@example(points=[(0.0, 0.0), (2e6, 0.0)], pieces=[], head_speed=5e-324)
@given(points=POINTS, pieces=PIECES, head_speed=WILD_FLOATS)
def test_set_path_answers_every_request(session, path_player, points, pieces, head_speed):
    from dragon_msgs.srv import SetPath
    proc, client = path_player
    _count('set_path')
    path, msgs = _path_fields(points, pieces)
    request = SetPath.Request(path=path, pieces=msgs, head_speed=head_speed)
    response, elapsed = session.call(client, request, GET_STATE_BOUND_S)
    assert response is not None, 'set_path unanswered after %.1f s: %r' % (elapsed, request)
    assert is_alive(proc), proc.output()
    if _surely_bad(points, pieces) or _outside(head_speed, SPEED_RANGE):
        assert not response.success, 'accepted an invalid path %r' % request
    if response.success:
        assert response.message == '' and response.length > 0.0 and response.duration > 0.0
    else:
        assert response.message


def test_set_path_after_fuzz_plays_the_next_good_path(session, path_player):
    """A 3-4-5 right angle of 7 m at 0.5 m/s: length 7 m, 14 s (closed form)."""
    from dragon_msgs.srv import SetPath
    _, client = path_player
    path, _ = _path_fields([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)], [])
    response, _ = session.call(client, SetPath.Request(path=path, head_speed=0.5),
                               GET_STATE_BOUND_S, resend_s=1.0)
    assert response is not None and response.success, response
    assert (response.length, response.duration) == (7.0, 14.0)


@settings(PLANNER_FUZZ, max_examples=25 * SCALE)
@example(points=[(0.0, 0.0), (math.inf, 0.0)], pieces=[], value=0.0)
@example(points=[], pieces=[], value=0.0)
@given(points=POINTS, pieces=PIECES, value=WILD_FLOATS)
def test_path_services_answer_every_request(session, planner, points, pieces, value):
    from dragon_msgs.srv import FirstContact, PathHeadSpeed
    planner.healthy()
    path, msgs = _path_fields(points, pieces)
    for name, request, bounds in (
            ('first_contact', FirstContact.Request(path=path, pieces=msgs, head_speed=value),
             SPEED_RANGE),
            ('path_head_speed', PathHeadSpeed.Request(path=path, pieces=msgs, speed_limit=value),
             (1e-3, 1000.0))):
        _count(name)
        response, elapsed = planner.call(name, request)
        _answered(planner, name, request, response, elapsed)
        if _surely_bad(points, pieces) or _outside(value, bounds):
            assert not response.success, 'accepted an invalid path %r' % request


def test_kinematics_survives_garbage_on_the_path_topic(session, path_player):
    """Random bytes and truncated paths on ``path``: the node stays up and takes the next path."""
    import random
    from nav_msgs.msg import Path
    from rclpy.serialization import serialize_message
    proc, _ = path_player
    from rclpy.qos import DurabilityPolicy, QoSProfile
    publisher = session.node.create_publisher(Path, '/fuzz_path/path', QoSProfile(
        depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))   # the topic's (graph_names)
    assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3),
                    session.executor)
    good = serialize_message(_path_fields([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)], [])[0])
    rng = random.Random(22)
    for i in range(60):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 400)))
        publisher.publish(good[:4] + data if i % 2 else good[:rng.randrange(0, len(good))])
        _count('path_topic')
    session.spin_for(1.0)
    assert is_alive(proc), proc.output()
    session.node.destroy_publisher(publisher)
    test_set_path_after_fuzz_plays_the_next_good_path(session, path_player)
