"""
Your path (#22) through the installed graph, from another process, as a robot stack would use it.

A ``nav_msgs/Path`` published on the kinematics node's ``path`` topic moves the dragon: every
handle of the frames it publishes is where the definition puts it, by the suite's own placement
(``polyline_reference``: circle-segment intersections walking back along the polyline). The
planner's ``first_contact`` on a looping route names the pair and time that shapely polygons of
that placement bracket to 1e-3 s; ``path_head_speed`` is the limit over the largest handle speed
ratio of finite differences of that placement. Bad paths are refused with reasons while the nodes
stay up and keep playing.
"""

import math

from graph_helpers import call_service, RosProcess, wait_for
from liveness import liveness_s
import numpy as np
from polyline_reference import place_on_polyline
import pytest
from shapely_benches import touching_pairs

pytestmark = pytest.mark.graph

NS = '/path_test'
BRACKET_S = 1e-3


def _geometry():
    from dragon_kinematics.bench import BenchGeometry   # the contest's benches (the default)
    return BenchGeometry()


def _zigzag():
    """Return a polyline: 40 m along +x, 30 m after 60 degrees left, 40 m after 45 right."""
    pts = [(0.0, 0.0), (40.0, 0.0)]
    for heading, leg in ((60.0, 30.0), (15.0, 40.0)):
        a = math.radians(heading)
        pts.append((pts[-1][0] + leg * math.cos(a), pts[-1][1] + leg * math.sin(a)))
    return np.array(pts)


def _loop():
    """Return a circle of 10 m as 800 points over 1.3 turns: the head comes round to its body."""
    theta = np.linspace(0.0, 2.6 * math.pi, 800)
    return np.column_stack((10.0 * np.sin(theta), 10.0 - 10.0 * np.cos(theta)))


def _path(points):
    from dragon_client.requests import path_of
    return path_of(points)


@pytest.fixture
def kinematics(ros_node):
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=50.0',
                      '-p', 'time_scale:=20.0', '-p', 'discovery_hold_s:=0.0', namespace=NS)
    yield ros_node
    proc.stop()


@pytest.fixture
def planner(ros_node):
    proc = RosProcess('dragon_planner', 'planner_node', namespace=NS)
    yield ros_node, proc
    proc.stop()


def _on_path(msg, xy, links):
    """Return (positions, reference, segments) if ``msg``'s head is on ``xy`` as due, else None."""
    got = np.array([(p.position.x, p.position.y) for p in msg.handles])
    expected, segments = place_on_polyline(xy, msg.scenario_time, links)
    if got.shape != expected.shape or np.hypot(*(got[0] - expected[0])) > 1e-3:
        return None   # a frame of the scenario played before the path arrived
    return got, expected, segments


def _vertex_near(points, xy, tol=1e-6):
    """Whether each point (H, 2) lies within ``tol`` m of a vertex of ``xy``."""
    return np.min(np.hypot(*(points[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)),
                  axis=1) < tol


def test_a_published_path_moves_every_handle_where_the_definition_puts_it(kinematics):
    from dragon_msgs.msg import DragonState
    from nav_msgs.msg import Path
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    node, executor = kinematics
    xy, links = _zigzag(), _geometry().link_lengths()
    length = float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))
    frames, matched = [], []

    def on_state(msg):
        frames.append(msg.scenario_time)
        found = _on_path(msg, xy, links)
        if found is not None:
            matched.append((msg, found))
    node.create_subscription(DragonState, NS + '/dragon_state', on_state, 1000)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    # Published once, whenever the node matches: the transient local path still reaches it.
    node.create_publisher(Path, NS + '/path', latched).publish(_path(xy))
    assert wait_for(lambda: len(matched) >= 40 and matched[-1][0].scenario_time > 0.8 * length,
                    liveness_s(8.0), executor), 'frames %d, on the path %d' % (
                        len(frames), len(matched))
    for msg, (got, expected, segments) in matched:
        np.testing.assert_allclose(got, expected, atol=1e-6, rtol=0.0)
        # The piece each handle is on (the extension behind the first point counts as 0);
        # a handle on a vertex belongs to either piece.
        same = np.array(msg.segments) == np.maximum(segments, 0)
        assert np.all(same | _vertex_near(got, xy)), msg.scenario_time
    # The head stops at the last point: the last frames hold it there.
    assert max(m.scenario_time for m, _ in matched) <= length + 1e-9


def _brute_force_contact(points, t_answer):
    """Shapely on the reference placement: no pair 1 ms before ``t_answer``; the pairs after."""
    geometry, links = _geometry(), _geometry().link_lengths()

    def pairs(t):
        return touching_pairs(place_on_polyline(points, t, links)[0], geometry)
    for t in np.arange(0.0, t_answer - BRACKET_S, 0.5):   # nothing touches earlier
        assert pairs(t) == [], t
    assert pairs(t_answer - BRACKET_S) == []
    return pairs(t_answer + BRACKET_S)


def test_first_contact_on_a_looping_route_and_the_head_speed(planner):
    from dragon_msgs.srv import FirstContact, PathHeadSpeed
    (node, executor), proc = planner
    client = node.create_client(FirstContact, NS + '/planner/first_contact')
    response = call_service(node, executor, client, FirstContact.Request(path=_path(_loop())),
                            timeout=liveness_s(3.0))
    assert response is not None and response.success, proc.output()
    assert response.contact and response.bench_a < response.bench_b
    after = _brute_force_contact(_loop(), response.time)
    assert (response.bench_a, response.bench_b) in after, (response, after)

    # The head speed for a 2 m/s limit: finite differences of the reference placement.
    client = node.create_client(PathHeadSpeed, NS + '/planner/path_head_speed')
    answer = call_service(node, executor, client, PathHeadSpeed.Request(
        path=_path(_zigzag()), speed_limit=2.0), timeout=liveness_s(3.0))
    assert answer is not None and answer.success, proc.output()
    # Handle speeds jump where a handle passes a corner: the answer is a one-sided limit there,
    # so the check is a supremum: no forward difference anywhere exceeds the answer's ratio,
    # and those just around head_s come within 1e-5 of it.
    links, h, xy = _geometry().link_lengths(), 1e-7, _zigzag()

    def ratio(s):
        return np.hypot(*(place_on_polyline(xy, s + h, links)[0]
                          - place_on_polyline(xy, s, links)[0]).T).max() / h
    answered = 2.0 / answer.head_speed
    near = max(ratio(s) for s in answer.head_s + np.linspace(-1e-5, 1e-5, 41))
    assert abs(near - answered) < 1e-5 * answered, (near, answered)
    assert max(ratio(s) for s in np.arange(0.0, 110.0, 0.25)) <= answered * (1.0 + 1e-6)


HAIRPIN = [(0.0, 0.0), (30.0, 0.0), (30.0 - 15.0 * math.cos(0.35), 15.0 * math.sin(0.35))]
BAD_PATHS = {
    'one point': ([(1.0, 2.0), (1.0, 2.0)], 'two distinct'),
    'NaN': ([(0.0, 0.0), (float('nan'), 1.0)], 'NaN'),
    'infinite': ([(0.0, 0.0), (float('inf'), 1.0)], 'infinite'),
    'too long': ([(0.0, 0.0), (200000.0, 0.0)], 'long'),
    'hairpin': (HAIRPIN, 'handle'),
}


def test_bad_paths_are_refused_with_reasons_and_the_nodes_stay_up(kinematics, planner):
    from dragon_msgs.srv import FirstContact, GetState, SetPath
    from nav_msgs.msg import Path
    node, executor = kinematics
    set_path = node.create_client(SetPath, NS + '/kinematics/set_path')
    contact = node.create_client(FirstContact, NS + '/planner/first_contact')
    good = call_service(node, executor, set_path, SetPath.Request(path=_path(_zigzag())),
                        timeout=liveness_s(2.0))
    assert good is not None and good.success, good
    assert abs(good.length - float(np.sum(np.hypot(*np.diff(_zigzag(), axis=0).T)))) < 1e-9
    for name, (points, word) in BAD_PATHS.items():
        for client, srv in ((set_path, SetPath), (contact, FirstContact)):
            answer = call_service(node, executor, client, srv.Request(path=_path(points)),
                                  timeout=liveness_s(2.0))
            assert answer is not None and not answer.success, (name, srv)
            assert word in answer.message, (name, answer.message)
            if name == 'hairpin':   # where it fails: the time and the handle
                assert 'at t = ' in answer.message, answer.message
    # Nothing given at all; a piece that is not one.
    from dragon_msgs.msg import PathPiece
    empty = call_service(node, executor, set_path, SetPath.Request(), timeout=liveness_s(1.0))
    assert not empty.success and 'empty' in empty.message
    odd = call_service(node, executor, set_path, SetPath.Request(pieces=[PathPiece(kind=7)]),
                       timeout=liveness_s(1.0))
    assert not odd.success and 'kind' in odd.message
    # A bad path on the topic: logged and on /diagnostics, the node plays on.
    statuses = []
    from diagnostic_msgs.msg import DiagnosticArray
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda a: statuses.extend(
        s for s in a.status if s.name == 'kinematics: path'), 10)
    node.create_publisher(Path, NS + '/path', 1).publish(_path(HAIRPIN))
    assert wait_for(lambda: any('refused' in s.message for s in statuses), liveness_s(4.0),
                    executor), [s.message for s in statuses]
    get_state = node.create_client(GetState, NS + '/kinematics/get_state')
    state = call_service(node, executor, get_state, GetState.Request(), timeout=liveness_s(1.0))
    assert state is not None and state.success, state
    assert _on_path(state.states[0], _zigzag(), _geometry().link_lengths()) is not None
    assert call_service(node, executor, contact, FirstContact.Request(
        path=_path(_zigzag())), timeout=liveness_s(3.0)).success


def test_a_volatile_publisher_is_met_when_the_durability_is_overridden(ros_node):
    """A stack's default (volatile) publisher, with the path subscription made volatile."""
    from dragon_msgs.msg import DragonState
    from nav_msgs.msg import Path
    node, executor = ros_node
    ns = '/path_volatile'
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=50.0',
                      '-p', 'time_scale:=20.0', '-p', 'discovery_hold_s:=0.0', '-p',
                      'qos_overrides.%s/path.subscription.durability:=volatile' % ns,
                      namespace=ns)
    try:
        xy, links = _zigzag(), _geometry().link_lengths()
        matched = []
        node.create_subscription(DragonState, ns + '/dragon_state', lambda m: matched.append(m)
                                 if _on_path(m, xy, links) is not None else None, 100)
        publisher = node.create_publisher(Path, ns + '/path', 1)   # volatile, reliable
        assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3),
                        executor), proc.output()
        publisher.publish(_path(xy))
        assert wait_for(lambda: len(matched) >= 5, liveness_s(2.0), executor), proc.output()
    finally:
        proc.stop()


def test_a_path_plays_from_a_default_a_latched_and_a_services_default_publisher(ros_node):
    """Play each: rclpy's default (volatile), latched before the node starts, services default."""
    from dragon_msgs.msg import DragonState
    from nav_msgs.msg import Path
    from rclpy.qos import (DurabilityPolicy, QoSProfile, qos_profile_services_default,
                           ReliabilityPolicy)
    node, executor = ros_node
    ns = '/path_profiles'
    links = _geometry().link_lengths()
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    # Three paths, each its own first leg, published in turn; the first before the node runs.
    paths = [np.array([(0.0, 0.0), (40.0 + k, 0.0), (40.0 + k, 30.0)]) for k in range(3)]
    heads = []
    node.create_subscription(DragonState, ns + '/dragon_state', heads.append, 100)
    first = node.create_publisher(Path, ns + '/path', latched)
    first.publish(_path(paths[0]))
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=50.0',
                      '-p', 'time_scale:=5.0', '-p', 'discovery_hold_s:=0.0', namespace=ns)
    try:
        publishers = [first, node.create_publisher(Path, ns + '/path', 10),
                      node.create_publisher(Path, ns + '/path', qos_profile_services_default)]
        for k, (publisher, xy) in enumerate(zip(publishers, paths)):
            if k:
                assert wait_for(lambda: publisher.get_subscription_count() > 0,
                                liveness_s(1.0), executor), proc.output()
                publisher.publish(_path(xy))
            assert wait_for(lambda: heads and _on_path(heads[-1], xy, links) is not None,
                            liveness_s(3.0), executor), (k, proc.output()[-2000:])
    finally:
        proc.stop()


def test_every_path_played_is_on_the_route_topic_stamped_at_its_start(kinematics):
    """
    From the topic and from set_path: each played path on kinematics/route, in order.

    A polyline comes back with its corners (to 1e-9 m); a line and a half circle of 5 m given as
    pieces comes back as its joints and points on the circle, at most 1 degree of turn apart
    (closed form: each point 5 m from the centre, 181 points after the line). A refused path is
    not played, so not published.
    """
    from dragon_msgs.srv import SetPath
    from dragon_client.requests import piece_of
    from nav_msgs.msg import Path
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    node, executor = kinematics
    routes = []
    node.create_subscription(Path, NS + '/kinematics/route', routes.append, QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    publisher = node.create_publisher(Path, NS + '/path', 1)
    assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3), executor)
    publisher.publish(_path(_zigzag()))
    assert wait_for(lambda: routes, liveness_s(0.5), executor)
    client = node.create_client(SetPath, NS + '/kinematics/set_path')
    pieces = [piece_of({'kind': 'line', 'start': (0.0, 0.0), 'end': (10.0, 0.0)}),
              piece_of({'kind': 'arc', 'center': (10.0, 5.0), 'radius': 5.0,
                        'start_angle': -math.pi / 2, 'sweep_angle': math.pi})]
    for request in (SetPath.Request(pieces=pieces),
                    SetPath.Request(path=_path([(0.0, 0.0), (0.0, 0.0)]))):   # refused
        response = call_service(node, executor, client, request, timeout=liveness_s(0.5))
        assert response is not None
    assert not response.success
    assert wait_for(lambda: len(routes) >= 2, liveness_s(0.5), executor), len(routes)
    executor.spin_once(timeout_sec=0.3)
    assert len(routes) == 2, [len(r.poses) for r in routes]
    xy = [np.array([(p.pose.position.x, p.pose.position.y) for p in r.poses]) for r in routes]
    np.testing.assert_allclose(xy[0], _zigzag(), atol=1e-9)
    np.testing.assert_allclose(xy[1][:2], [(0.0, 0.0), (10.0, 0.0)], atol=1e-9)
    assert len(xy[1]) == 2 + 180
    np.testing.assert_allclose(np.hypot(xy[1][1:, 0] - 10.0, xy[1][1:, 1] - 5.0), 5.0,
                               atol=1e-9)
    np.testing.assert_allclose(xy[1][-1], (10.0, 10.0), atol=1e-9)
    assert all(r.header.frame_id == 'dragon' for r in routes)
    stamps = [r.header.stamp.sec + 1e-9 * r.header.stamp.nanosec for r in routes]
    assert 0 < stamps[0] < stamps[1]      # the node clock when each playback started
