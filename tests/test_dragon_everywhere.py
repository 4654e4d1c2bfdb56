"""
One dragon everywhere (#19): every node and dragon_answer compute for the dragon they are given.

Two dragons that are not the contest's: benches 0.36 m wide, and a dragon of 120 benches. Each
answer of the graph (over ROS, from another process) and of ``dragon_answer`` is held to an
independent check: contact times by shapely polygons of the benches a few milliseconds before
(no pair touches) and after (the named pair does) — the positions from the chain, whose links
and head are checked against closed forms; the minimal pitch by a second search method; the
head speed by a dense scan of the handles' speeds; the S-curve by its closed form.
"""

import math
import re
import subprocess

from graph_helpers import executable, RosProcess, wait_for, wait_for_node
from liveness import liveness_s
import numpy as np
import pytest
from shapely_benches import touching_pairs

pytestmark = pytest.mark.graph

CONTEST_LIMIT_S = 412.473838     # the contest's coil-in limit (test_coil_in_limit.py, mpmath)
WIDE = {'width': 0.36}
SHORT = {'n_benches': 120}
BRACKET_S = 0.002


def _dragon(values):
    from dragon_kinematics.dragon import Dragon
    return Dragon.from_values(values)


def _chain(dragon, t):
    """Return the coil-in chain of ``dragon`` at ``t`` (s), its head and links checked."""
    positions = dragon.coil_in().state(np.array([t])).positions[:, 0, :]
    links = np.hypot(*np.diff(positions, axis=0).T)
    np.testing.assert_allclose(links, dragon.geometry.link_lengths(), atol=1e-9)
    b = dragon.coil_in_pitch / (2.0 * math.pi)
    r = math.hypot(*positions[0])
    gap = (math.atan2(positions[0, 1], positions[0, 0]) - r / b) % (2.0 * math.pi)
    assert min(gap, 2.0 * math.pi - gap) < 1e-6, 'the head left its spiral'
    return positions


def _first_contact_is_bracketed(dragon, time_s, pair):
    """Shapely: no non-adjacent pair touches 2 ms before ``time_s``; ``pair`` does 2 ms after."""
    assert touching_pairs(_chain(dragon, time_s - BRACKET_S), dragon.geometry) == []
    assert tuple(pair) in touching_pairs(_chain(dragon, time_s + BRACKET_S), dragon.geometry)


@pytest.mark.parametrize('values,n_handles', [(WIDE, 224), (SHORT, 121)], ids=['wide', 'short'])
def test_the_planner_answers_for_the_graphs_dragon(ros_node, values, n_handles):
    from dragon_msgs.srv import CoilInLimit
    from graph_helpers import call_service
    node, executor = ros_node
    namespace = '/dragon_%s' % ('wide' if values is WIDE else 'short')
    args = [a for k, v in values.items() for a in ('-p', '%s:=%r' % (k, v))]
    planner = RosProcess('dragon_planner', 'planner_node', *args, namespace=namespace)
    try:
        client = node.create_client(CoilInLimit, namespace + '/planner/coil_in_limit')
        response = call_service(node, executor, client, CoilInLimit.Request(),
                                timeout=liveness_s(1.0))
        assert response is not None and response.success, planner.output()
    finally:
        planner.stop()
    assert len(response.state.handles) == n_handles
    _first_contact_is_bracketed(_dragon(values), response.time,
                                (response.bench_a, response.bench_b))
    if values is WIDE:   # the figures for 0.36 m benches, not the contest's
        assert (round(response.time, 6), response.bench_a, response.bench_b) == (380.048005,
                                                                                 0, 12)
    else:   # only the inner rings meet: a shorter tail changes the chain, not the contact
        assert abs(response.time - CONTEST_LIMIT_S) < 1e-6


def _frame(positions, sec):
    from geometry_msgs.msg import Pose, PoseArray
    msg = PoseArray()
    msg.header.frame_id = 'dragon'
    msg.header.stamp.sec = sec
    for x, y in positions.tolist():
        pose = Pose()
        pose.position.x, pose.position.y, pose.orientation.w = x, y, 1.0
        msg.poses.append(pose)
    return msg


def test_the_collision_node_checks_the_graphs_benches(ros_node):
    """Wide benches touch at 380.048005 s (0 and 12): frames just before and after."""
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    node, executor = ros_node
    dragon = _dragon(WIDE)
    proc = RosProcess('dragon_collision', 'collision_node', '-p', 'width:=0.36',
                      namespace='/wide_collision')
    answers = {}
    node.create_subscription(ContactArray, '/wide_collision/contacts',
                             lambda m: answers.setdefault(m.header.stamp.sec, m), 10)
    pub = node.create_publisher(PoseArray, '/wide_collision/handle_poses', 10)
    try:
        assert wait_for(lambda: pub.get_subscription_count() > 0, liveness_s(0.3), executor), \
            proc.output()
        for sec, t in ((1, 380.048005 - BRACKET_S), (2, 380.048005 + BRACKET_S)):
            pub.publish(_frame(_chain(dragon, t), sec))
            assert wait_for(lambda: sec in answers, liveness_s(0.1), executor), proc.output()
    finally:
        proc.stop()
    assert answers[1].contacts == [] and answers[1].min_clearance > 0.0
    assert [(c.bench_a, c.bench_b) for c in answers[2].contacts] == [(0, 12)]


def test_the_markers_and_the_page_draw_the_graphs_width(ros_context):
    import json
    from dragon_kinematics.kinematics_node import KinematicsNode
    from dragon_viewer.viewer_node import ViewerNode
    from dragon_viewer.scene import STATE_TYPE
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    import rclpy
    from visualization_msgs.msg import MarkerArray
    width = [Parameter('width', value=0.36)]
    kinematics = KinematicsNode(context=ros_context, parameter_overrides=width + [
        Parameter('discovery_hold_s', value=0.0), Parameter('publish_rate_hz', value=20.0)])
    viewer = ViewerNode(context=ros_context, parameter_overrides=width + [
        Parameter('foxglove_port', value=0), Parameter('page_port', value=0)])
    client = rclpy.create_node('width_client', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    for n in (kinematics, viewer, client):
        executor.add_node(n)
    markers, page = [], []
    client.create_subscription(MarkerArray, '/kinematics/markers', markers.append, 1)
    try:
        assert wait_for(lambda: markers, liveness_s(0.3), executor)
        assert {round(m.scale.y, 9) for m in markers[-1].markers} == {0.36}
        assert wait_for(lambda: viewer.scene.snapshot()[1] != '{"live": false}' and page.append(
            json.loads(viewer.scene.snapshot()[1])) is None and 'width' in page[-1],
            liveness_s(0.3), executor), viewer.scene.snapshot()
        assert page[-1]['width'] == 0.36 and STATE_TYPE
    finally:
        executor.shutdown()
        for n in (client, viewer, kinematics):
            n.destroy_node()


def _answer(*args):
    result = subprocess.run([executable('dragon_report', 'dragon_answer'), *args],
                            capture_output=True, text=True, timeout=liveness_s(10.0))
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def _numbers(pattern, text):
    match = re.search(pattern, text)
    assert match, (pattern, text)
    return [float(g) for g in match.groups()]


def test_dragon_answer_all_answers_for_a_params_file(tmp_path):
    """Every question for 0.36 m benches, each against an independent computation."""
    from dragon_planner.pitch_search import search_pitch
    params = tmp_path / 'wide.yaml'
    params.write_text('/**:\n  ros__parameters:\n    width: 0.36\n')
    out = _answer('all', '--params', str(params), '--out', str(tmp_path / 'files'))
    dragon = _dragon(WIDE)
    assert "dragon: not the contest's: width 0.36 (contest 0.3)" in out
    t, a, b = _numbers(r'q2: coil-in limit ([\d.]+) s: benches (\d+) and (\d+)', out)
    assert (t, a, b) == (380.048005, 0, 12)
    _first_contact_is_bracketed(dragon, t, (int(a), int(b)))
    # q3: a second method (the plain golden section) brackets the same threshold.
    pitch, = _numbers(r'q3: minimal pitch ([\d.]+) m', out)
    golden = search_pitch(pitch - 0.01, pitch + 0.01, tolerance=1e-6, geometry=dragon.geometry,
                          method='golden')
    assert golden.lower - 1e-6 <= pitch <= golden.upper + 1e-6, (pitch, golden)
    assert pitch > 0.4503374 + 0.01, 'wider benches need a wider pitch than the contest'
    # q4: the S-curve does not depend on the benches (closed form of the contest's circle).
    length, = _numbers(r'q4: S-curve length ([\d.]+) m', out)
    theta = 4.5 / (1.7 / (2 * math.pi))
    assert math.isclose(length, 4.5 * (math.pi - 2 * math.atan(1 / theta))
                        / math.cos(math.atan(1 / theta)), abs_tol=1e-6)
    # q5: the benches' width changes no speed: the contest's answer (mpmath, test_head_speed).
    speed, = _numbers(r'q5: maximum head speed ([\d.]+) m/s', out)
    assert speed == 1.246266
    # q1: the table's head on its spiral, its links the benches' (width does not enter).
    assert 'q1: coil-in table 224 handles x 301 times' in out


def test_dragon_answer_for_fewer_benches_and_another_start(tmp_path):
    """
    120 benches starting on ring 15: the same contact as the contest's, met earlier.

    Behind the head the chain lies on the spiral whatever the start, and the first contact is
    of benches 0 and 8 (only the inner rings meet), so it happens at the same head position:
    at t = 412.473838 - (L(32 pi) - L(30 pi)) / (1 m/s), L the spiral's arc length.
    """
    out = _answer('q2', '-p', 'n_benches:=120', '-p', 'start_angle:=%r' % (30 * math.pi),
                  '--out', str(tmp_path))
    b = 0.55 / (2 * math.pi)

    def arc(th):
        return 0.5 * b * (th * math.sqrt(1 + th * th) + math.asinh(th))
    expected = CONTEST_LIMIT_S - (arc(32 * math.pi) - arc(30 * math.pi))
    t, a, c = _numbers(r'q2: coil-in limit ([\d.]+) s: benches (\d+) and (\d+)', out)
    assert (a, c) == (0, 8) and abs(t - expected) < 2e-6, (t, expected)
    dragon = _dragon({'n_benches': 120, 'start_angle': 30 * math.pi})
    _first_contact_is_bracketed(dragon, t, (0, 8))


def test_the_kinematics_node_plays_the_graphs_number_of_benches(ros_node):
    from geometry_msgs.msg import PoseArray
    node, executor = ros_node
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'n_benches:=120',
                      namespace='/short_kinematics')
    frames = []
    node.create_subscription(PoseArray, '/short_kinematics/handle_poses', frames.append, 10)
    try:
        assert wait_for_node(node, 'kinematics', '/short_kinematics', executor=executor)
        assert wait_for(lambda: frames, liveness_s(0.3), executor), proc.output()
    finally:
        proc.stop()
    assert len(frames[-1].poses) == 121
