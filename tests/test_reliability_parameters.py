"""
Invalid parameters, at start and at runtime, are refused with a reason and change nothing.

At start: each node is started with one bad ``-p`` value (out of range, wrong type, unknown
scenario, impossible bench geometry); it must stay up, say why it refused, report the default
through get_parameters and keep working. At runtime: every bad value is sent through
``/dragon/<node>/set_parameters`` from this process; each must be refused with a reason, the old
value must stay, and the node must keep publishing correct frames (closed forms: the head on the
base spiral r = 0.55 / (2 pi) theta, handles 2.86 / 1.65 m apart).
"""

import math
import os
import subprocess
import sys

from graph_helpers import RosProcess, wait_for
from liveness import liveness_s
import numpy as np
import pytest
from reliability_helpers import expected_links, get_parameters, is_alive, links_of
from reliability_helpers import pose_positions, record_figure, record_inputs, RosSession
from reliability_helpers import set_parameters

TRIED = []

pytestmark = pytest.mark.graph

BASE_B = 0.55 / (2.0 * math.pi)

# (case id, package, executable, node, '-p' assignment, parameter, value it must keep)
START_CASES = [
    ('rate_negative', 'dragon_kinematics', 'kinematics_node', 'kinematics',
     'publish_rate_hz:=-5.0', 'publish_rate_hz', 10.0),
    ('rate_wrong_type', 'dragon_kinematics', 'kinematics_node', 'kinematics',
     'publish_rate_hz:=fast', 'publish_rate_hz', 10.0),
    ('scenario_unknown', 'dragon_kinematics', 'kinematics_node', 'kinematics',
     'scenario:=nope', 'scenario', 'coil_in'),
    ('collision_tolerance_negative', 'dragon_collision', 'collision_node', 'collision',
     'link_tolerance:=-1.0', 'link_tolerance', 1e-3),
    ('planner_timeout_negative', 'dragon_planner', 'planner_node', 'planner',
     'request_timeout_s:=-1.0', 'request_timeout_s', 60.0),
]


@pytest.fixture(scope='module')
def session():
    ros = RosSession('parameters_client')
    yield ros
    ros.close()
    record_inputs('parameters', len(TRIED))


@pytest.fixture(scope='module')
def started_with_bad_values():
    """Start every START_CASES node at once, each in its own namespace; stop them after."""
    procs = {}
    for i, (case, package, exe, _, assignment, _, _) in enumerate(START_CASES):
        procs[case] = RosProcess(package, exe, '-p', assignment, namespace='/param%d' % i)
    yield procs
    for proc in procs.values():
        proc.stop()


def _head_on_base_spiral(positions):
    """Check a frame: head on the base coil-in spiral, every handle one link behind the last."""
    np.testing.assert_allclose(links_of(positions), expected_links(), atol=1e-6)
    x, y = positions[0]
    theta = math.hypot(x, y) / BASE_B
    assert 20 * math.pi < theta <= 32 * math.pi + 1e-9
    # On r = b theta the polar angle of the point is theta itself (mod 2 pi).
    gap = (math.atan2(y, x) - theta) % (2 * math.pi)
    assert min(gap, 2 * math.pi - gap) < 1e-6


def _next_frame(session, topic, timeout=None):
    from geometry_msgs.msg import PoseArray
    frames = []
    sub = session.node.create_subscription(PoseArray, topic, frames.append, 10)
    try:
        wait_for(lambda: frames, liveness_s(0.3) if timeout is None else timeout,
                 session.executor)
    finally:
        session.node.destroy_subscription(sub)
    return pose_positions(frames[-1].poses) if frames else None


@pytest.mark.parametrize('case,package,exe,node,assignment,name,kept', START_CASES,
                         ids=[c[0] for c in START_CASES])
def test_bad_value_at_start_is_refused(session, started_with_bad_values, case, package, exe,
                                       node, assignment, name, kept):
    proc = started_with_bad_values[case]
    TRIED.append(assignment)
    namespace = '/param%d' % [c[0] for c in START_CASES].index(case)
    values = get_parameters(session, '%s/%s' % (namespace, node), [name], timeout=liveness_s(0.3))
    assert values is not None, 'no parameter service; output:\n' + proc.output()
    assert is_alive(proc), 'the node died on a bad start value:\n' + proc.output()
    assert values[name] == kept, (values, proc.output())
    output = proc.output()
    assert 'refused' in output and (name in output or 'geometry' in output), output
    if node == 'kinematics':
        positions = _next_frame(session, namespace + '/handle_poses')
        assert positions is not None, proc.output()
        _head_on_base_spiral(positions)
    elif node == 'collision':
        result = _check_one_frame(session, namespace)
        assert result is not None, 'no contacts for a good frame:\n' + proc.output()
        # At t = 100 s of the base coil-in nothing touches (ring neighbours ~0.25 m apart).
        assert result.contacts == [] and 0.0 < result.min_clearance < 0.55
    assert is_alive(proc), proc.output()


# (case id, package, executable, '-p' assignment, words the one refusal line must hold)
DRAGON_START_CASES = [
    ('hole_offset_impossible', 'dragon_kinematics', 'kinematics_node', 'hole_offset:=1.2',
     'hole_offset 1.2 leaves no handle spacing'),
    ('n_benches_two', 'dragon_kinematics', 'kinematics_node', 'n_benches:=2',
     "parameter 'n_benches': 2 is not in [3, 10000]"),
    ('pitch_small', 'dragon_kinematics', 'kinematics_node', 'coil_in_pitch:=0.001',
     "parameter 'coil_in_pitch': 0.001 is not in [0.05, 10]"),
    # rcl reads a subnormal (strtod: ERANGE) as a string; a runtime set is read-only anyway.
    ('pitch_subnormal', 'dragon_kinematics', 'kinematics_node', 'coil_in_pitch:=5.0e-324',
     "'5.0e-324' is not of the parameter's type (a number); it is not a normal double"),
    # YAML 1.1, which rcl parses -p values with, reads 5e-324 (no dot) as a string.
    ('pitch_yaml_string', 'dragon_kinematics', 'kinematics_node', 'coil_in_pitch:=5e-324',
     "'5e-324' is not of the parameter's type (a number); write it with a dot, e.g. "
     '5.0e-324'),
    ('pitch_wrong_type', 'dragon_kinematics', 'kinematics_node', 'coil_in_pitch:=[1.0, 2.0]',
     "parameter 'coil_in_pitch'"),
    ('collision_geometry_impossible', 'dragon_collision', 'collision_node', 'body_length:=0.5',
     'hole_offset 0.275 leaves no handle spacing on a bench of body_length 0.5'),
    ('planner_circle_too_small', 'dragon_planner', 'planner_node', 'turnaround_radius:=0.3',
     "parameter 'turnaround_radius': 0.3 is not in [0.5, 100]"),
    ('viewer_width_negative', 'dragon_viewer', 'viewer_node', 'width:=-0.3',
     "parameter 'width': -0.3 is not in [0.001, 10]"),
]


@pytest.mark.parametrize('case,package,exe,assignment,words', DRAGON_START_CASES,
                         ids=[c[0] for c in DRAGON_START_CASES])
def test_a_bad_dragon_at_start_stops_the_node_with_one_line(case, package, exe,
                                                            assignment, words):
    """The dragon must be the same everywhere: a node refuses to compute for another one."""
    TRIED.append(assignment)
    proc = RosProcess(package, exe, '-p', assignment, '-p', 'foxglove_port:=0', '-p',
                      'page_port:=0', namespace='/bad_dragon_%s' % case)
    try:
        code = proc.popen.wait(timeout=liveness_s(0.3))
    finally:
        proc.stop()
    output = proc.output()
    assert code == 2, output
    assert words in output and 'Traceback' not in output, output


def _check_one_frame(session, namespace):
    """Publish the base coil-in frame at t = 100 s to a collision node; return its answer."""
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import Pose, PoseArray
    msg = PoseArray()
    msg.header.frame_id = 'dragon'
    msg.header.stamp.sec = 77
    for x, y in coil_in().state(np.array([100.0])).positions[:, 0, :].tolist():
        pose = Pose()
        pose.position.x, pose.position.y, pose.orientation.w = x, y, 1.0
        msg.poses.append(pose)
    answers = []
    sub = session.node.create_subscription(ContactArray, namespace + '/contacts',
                                           answers.append, 10)
    pub = session.node.create_publisher(PoseArray, namespace + '/handle_poses', 10)
    try:
        if not wait_for(lambda: pub.get_subscription_count() > 0, liveness_s(0.3),
                        session.executor):
            return None
        pub.publish(msg)
        wait_for(lambda: answers, liveness_s(0.1), session.executor)
    finally:
        session.node.destroy_publisher(pub)
        session.node.destroy_subscription(sub)
    return answers[0] if answers else None


# --- runtime -----------------------------------------------------------------------------------

KINEMATICS_BAD = [
    ('publish_rate_hz', -5.0), ('publish_rate_hz', 0.0), ('publish_rate_hz', 1e9),
    ('publish_rate_hz', math.nan), ('publish_rate_hz', 'fast'), ('publish_rate_hz', 10),
    ('scenario', 'nope'), ('scenario', ''), ('scenario', 3.0),
    ('coil_in_pitch', -1.0), ('coil_in_pitch', math.inf), ('coil_in_pitch', math.nan),
    ('coil_in_pitch', 1e-9), ('coil_in_pitch', 5e-324), ('coil_in_pitch', 0.6),
    ('turnaround_pitch', 1e-323), ('head_speed', 0.0), ('head_speed', -1.0),
    ('head_speed', math.inf), ('head_speed', 2.0), ('start_angle', 0.0),
    ('head_length', 0.0), ('head_length', 0.4), ('body_length', -2.2), ('width', -0.3),
    ('width', 1e9), ('hole_offset', 1.2), ('hole_offset', -0.275), ('n_benches', 0),
    ('n_benches', 2.5), ('n_benches', -223), ('time_scale', -1.0), ('time_scale', math.nan),
    ('t_start', 5.0), ('t_end', -1.0), ('t_start', math.inf), ('loop', 'yes'),
    ('frame_id', 5), ('no_such_parameter', 1.0),
]
COLLISION_BAD = [
    ('link_tolerance', -1.0), ('link_tolerance', 0.0), ('link_tolerance', 2.0),
    ('link_tolerance', math.nan), ('link_tolerance', 'tight'), ('hole_offset', 1.2),
    ('body_length', 0.5), ('width', 'wide'), ('n_benches', 0), ('head_length', math.inf),
    ('no_such_parameter', True),
]
PLANNER_BAD = [
    ('request_timeout_s', -1.0), ('request_timeout_s', 0.0), ('request_timeout_s', math.nan),
    ('request_timeout_s', 'soon'), ('ga_population', 1), ('ga_population', 0),
    ('ga_population', 2.5), ('ga_generations', 0), ('ga_generations', -5), ('frame_id', 5),
]


@pytest.fixture(scope='module')
def running(session):
    """Kinematics and collision under /dragon (the collision node checks the kinematics frames)."""
    kinematics = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=10.0')
    collision = RosProcess('dragon_collision', 'collision_node')
    yield {'kinematics': kinematics, 'collision': collision}
    collision.stop()
    kinematics.stop()


def _refuse_all(session, node_path, bad, proc):
    """Send each bad value on its own; return the number sent. Every one must be refused."""
    from rclpy.parameter import Parameter
    names = sorted({name for name, _ in bad if name != 'no_such_parameter'})
    before = get_parameters(session, node_path, names, timeout=liveness_s(0.3))
    assert before is not None, proc.output()
    for name, value in bad:
        TRIED.append((name, value))
        results = set_parameters(session, node_path, [Parameter(name, value=value)])
        assert results is not None, 'set_parameters unanswered for %s=%r' % (name, value)
        assert len(results) == 1
        assert not results[0].successful, 'accepted %s = %r' % (name, value)
        assert results[0].reason, 'refused %s = %r without a reason' % (name, value)
        assert is_alive(proc), proc.output()
    after = get_parameters(session, node_path, names)
    assert after == before or _same(after, before), (before, after)
    return len(bad)


def _same(a, b):
    return all(a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k]) and math.isnan(b[k]))
               for k in a)


def test_bad_values_at_runtime_leave_kinematics_as_it_was(session, running):
    proc = running['kinematics']
    sent = _refuse_all(session, '/dragon/kinematics', KINEMATICS_BAD, proc)
    record_figure('parameters: kinematics runtime refusals', sent)
    positions = _next_frame(session, '/dragon/handle_poses')
    assert positions is not None, proc.output()
    _head_on_base_spiral(positions)


def test_bad_values_at_runtime_leave_collision_as_it_was(session, running):
    from dragon_msgs.msg import ContactArray
    proc = running['collision']
    sent = _refuse_all(session, '/dragon/collision', COLLISION_BAD, proc)
    record_figure('parameters: collision runtime refusals', sent)
    contacts = []
    sub = session.node.create_subscription(ContactArray, '/dragon/contacts', contacts.append, 10)
    try:
        assert wait_for(lambda: len(contacts) >= 3, liveness_s(0.3), session.executor), \
            proc.output()
    finally:
        session.node.destroy_subscription(sub)
    # The first minute of the base coil-in is clear: ring neighbours stay ~0.25 m apart.
    assert all(c.contacts == [] and 0.0 < c.min_clearance < 0.55 for c in contacts)


def test_a_valid_value_after_the_refusals_is_applied(session, running):
    from rclpy.parameter import Parameter
    results = set_parameters(session, '/dragon/kinematics',
                             [Parameter('publish_rate_hz', value=20.0)])
    assert results is not None and results[0].successful, results
    assert get_parameters(session, '/dragon/kinematics',
                          ['publish_rate_hz'])['publish_rate_hz'] == 20.0


@pytest.fixture
def busy_cores():
    """Keep every core busy with a CPU-burning process for the test; killed afterwards."""
    burners = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
               for _ in range(os.cpu_count() or 2)]
    try:
        yield len(burners)
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()


def test_scenario_sets_are_answered_while_every_core_is_busy(session, running, busy_cores):
    """A scenario change rebuilds the scenario; its answer must still come under load."""
    from rclpy.parameter import Parameter
    from visualization_msgs.msg import MarkerArray
    # The heaviest playback there is: a fast rate, and a marker reader so markers are built too.
    markers = session.node.create_subscription(MarkerArray, '/dragon/kinematics/markers',
                                               lambda _: None, 1)
    bound = liveness_s(0.1)
    try:
        # (node, value, whether it is accepted): the dragon's width is read-only everywhere.
        sets = [('/dragon/kinematics', Parameter('publish_rate_hz', value=200.0), True),
                ('/dragon/kinematics', Parameter('scenario', value='turnaround'), True),
                ('/dragon/kinematics', Parameter('scenario', value='nope'), False),
                ('/dragon/kinematics', Parameter('scenario', value='coil_in'), True),
                ('/dragon/kinematics', Parameter('width', value=0.32), False),
                ('/dragon/collision', Parameter('link_tolerance', value=2e-3), True),
                ('/dragon/collision', Parameter('width', value=0.32), False),
                ('/dragon/collision', Parameter('link_tolerance', value=1e-3), True)]
        for node_path, value, accepted in sets:
            results = set_parameters(session, node_path, [value], timeout=bound)
            assert results is not None, 'set_parameters unanswered within %.0f s for %s on ' \
                '%s with %d cores busy' % (bound, value.value, node_path, busy_cores)
            assert results[0].successful == accepted, (value.name, value.value, results)
        assert get_parameters(session, '/dragon/kinematics', ['width', 'scenario'],
                              timeout=bound) == {'width': 0.30, 'scenario': 'coil_in'}
    finally:
        session.node.destroy_subscription(markers)
        set_parameters(session, '/dragon/kinematics',
                       [Parameter('publish_rate_hz', value=10.0)], timeout=bound)
    positions = _next_frame(session, '/dragon/handle_poses')
    assert positions is not None, running['kinematics'].output()
    _head_on_base_spiral(positions)


@pytest.fixture(scope='module')
def planner():
    proc = RosProcess('dragon_planner', 'planner_node')
    yield proc
    proc.stop()


def test_bad_values_at_runtime_leave_planner_as_it_was(session, planner):
    sent = _refuse_all(session, '/dragon/planner', PLANNER_BAD, planner)
    record_figure('parameters: planner runtime refusals', sent)


def _playback_messages(session, namespace):
    """Subscribe to /diagnostics; return (messages of '<kinematics>: playback', subscription)."""
    from diagnostic_msgs.msg import DiagnosticArray
    seen = []

    def on_array(array):
        seen.extend(s.message for s in array.status if s.name == 'kinematics: playback'
                    and s.hardware_id)
    return seen, session.node.create_subscription(DiagnosticArray, '/diagnostics', on_array, 10)


def test_playback_stops_of_both_kinds_in_any_order_keep_kinematics_alive(session, ros_context):
    """
    D2: a playback that finished, then could not place the chain, then finished again.

    A finished playback is an INFO stop, a chain that cannot be placed an ERROR stop, each
    from its own call site of the logger (rclpy refuses a second severity at one site). Past
    the spiral's centre the head now stops there (s_max = L(32 pi) = 442.59 m), so a window
    ending at 450 s finishes too: the process stops twice that way, windows ending at 441 and
    450 s, and the two kinds are taken in any order on a node of this process.
    """
    from dragon_kinematics.kinematics_node import KinematicsNode
    from rclpy.parameter import Parameter
    namespace = '/d2'
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 't_start:=440.0', '-p',
                      't_end:=441.0', '-p', 'time_scale:=100.0', '-p', 'publish_rate_hz:=50.0',
                      '-p', 'discovery_hold_s:=0.0', '-p', 'stop_at_end:=true',
                      namespace=namespace)
    seen, sub = _playback_messages(session, namespace)
    node_path = namespace + '/kinematics'
    try:
        for t_end in (None, 450.0, 441.0):
            if t_end is not None:
                seen.clear()
                results = set_parameters(session, node_path, [Parameter('t_end', value=t_end)])
                assert results is not None and results[0].successful, (results, proc.output())
            assert wait_for(lambda: any('reached t_end' in m for m in seen), liveness_s(0.2),
                            session.executor), (seen[-3:], proc.output())
            session.spin_for(0.5)   # the logger's failure came ~2 s late: give it room
            assert is_alive(proc), proc.output()
        assert 'Logger severity cannot be changed' not in proc.output()
    finally:
        session.node.destroy_subscription(sub)
        proc.stop()
    node = KinematicsNode(context=ros_context, parameter_overrides=[
        Parameter('discovery_hold_s', value=0.0)])
    try:
        for why, error in (('finished', False), ('cannot place', True), ('finished', False),
                           ('cannot place', True)):
            node._stop(why, error=error)        # raised ValueError at the second severity
            assert node._stopped and node._stop_state == (why if error else 'finished')
    finally:
        node.destroy_node()
