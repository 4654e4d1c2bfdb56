"""
QoS overrides of the hot topics: ``qos_overrides.<topic>.<publisher|subscription>.<policy>``.

A BEST_EFFORT writer never reaches a RELIABLE reader (DDS request/offer rule), so each case
shows the override at work through who receives what: the kinematics node's poses with the
publisher overridden to best effort reach a best-effort reader but no longer a reliable one,
and the collision node's pose subscription overridden to best effort checks frames from a
best-effort publisher that it ignores by default. Nodes run in this process (one context per
test); an invalid override stops the installed executable with exit code 2 and the reason.
"""

from graph_helpers import RosProcess, wait_for
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

FRAMES = 20


def _qos(reliable):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT)


@pytest.mark.parametrize('override', [None, 'best_effort'])
def test_publisher_override_reaches_only_compatible_readers(ros_node, override):
    from dragon_kinematics.kinematics_node import KinematicsNode
    from geometry_msgs.msg import PoseArray
    from rclpy.parameter import Parameter
    from rclpy.qos import ReliabilityPolicy
    node, executor = ros_node
    name = 'qos_overrides./handle_poses.publisher.reliability'
    overrides = [Parameter('publish_rate_hz', value=50.0),
                 Parameter('discovery_hold_s', value=0.0)]
    if override:
        overrides.append(Parameter(name, value=override))
    kinematics = KinematicsNode(context=node.context, parameter_overrides=overrides)
    executor.add_node(kinematics)
    try:
        got = {True: 0, False: 0}
        for reliable in got:
            node.create_subscription(
                PoseArray, '/handle_poses',
                lambda _, reliable=reliable: got.__setitem__(reliable, got[reliable] + 1),
                _qos(reliable))
        assert wait_for(lambda: got[False] >= FRAMES, 30.0, executor)
        offered = [i.qos_profile.reliability
                   for i in node.get_publishers_info_by_topic('/handle_poses')]
        assert kinematics.get_parameter(name).value == (override or 'reliable')
        if override:
            assert offered == [ReliabilityPolicy.BEST_EFFORT]
            assert got[True] == 0
        else:
            assert offered == [ReliabilityPolicy.RELIABLE]
            assert wait_for(lambda: got[True] >= FRAMES, 30.0, executor)
    finally:
        executor.remove_node(kinematics)
        kinematics.destroy_node()


@pytest.mark.parametrize('override', [None, 'best_effort'])
def test_subscription_override_lets_a_best_effort_publisher_in(ros_node, override):
    from dragon_collision.collision_node import CollisionNode
    from dragon_ros.cdr import encode_pose_array
    from dragon_ros.state_messages import handle_yaw
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    from rclpy.parameter import Parameter
    import numpy as np
    node, executor = ros_node
    overrides = []
    if override:
        overrides.append(Parameter('qos_overrides./handle_poses.subscription.reliability',
                                   value=override))
    collision = CollisionNode(context=node.context, parameter_overrides=overrides)
    executor.add_node(collision)
    try:
        positions = coil_in().state(np.array([0.0])).positions[:, 0, :]
        frame = encode_pose_array(0, 0, 'dragon', positions, handle_yaw(positions))
        publisher = node.create_publisher(PoseArray, '/handle_poses', _qos(False))
        seen = {'frames': 0, 'contacts': 0}
        node.create_subscription(PoseArray, '/handle_poses',
                                 lambda _: seen.__setitem__('frames', seen['frames'] + 1),
                                 _qos(False))
        node.create_subscription(ContactArray, '/contacts',
                                 lambda _: seen.__setitem__('contacts', seen['contacts'] + 1),
                                 _qos(True))

        def published(key, count):
            publisher.publish(frame)
            return seen[key] >= count
        if override:
            assert wait_for(lambda: published('contacts', FRAMES), 30.0, executor)
            assert publisher.get_subscription_count() == 2
        else:
            # This reader gets the frames, the collision node never matches and checks none.
            assert wait_for(lambda: published('frames', FRAMES), 30.0, executor)
            assert publisher.get_subscription_count() == 1
            assert seen['contacts'] == 0
    finally:
        executor.remove_node(collision)
        collision.destroy_node()


@pytest.mark.parametrize('policy, value, word', [
    ('reliability', 'sometimes', 'sometimes'),
    ('history', 'keep_most', 'keep_most'),
    ('depth', 0, 'depth must be >= 1'),
    ('depth', 'ten', 'depth'),
])
def test_invalid_override_is_refused_at_start(ros_context, policy, value, word):
    from dragon_kinematics.kinematics_node import KinematicsNode
    from dragon_ros.qos_overrides import QosOverrideError
    from rclpy.parameter import Parameter
    name = 'qos_overrides./handle_poses.publisher.' + policy
    with pytest.raises(QosOverrideError) as refused:
        KinematicsNode(context=ros_context, parameter_overrides=[Parameter(name, value=value)])
    text = str(refused.value)
    assert 'publisher of /handle_poses' in text and word in text and name in text


def test_invalid_override_stops_the_executable_with_exit_code_2():
    name = 'qos_overrides./dragon/contacts.publisher.reliability'
    proc = RosProcess('dragon_collision', 'collision_node', '-p', name + ':=sometimes')
    code, output = proc.wait(60.0)
    assert code == 2, output
    assert name in output and 'sometimes' in output and 'Traceback' not in output


def test_depth_zero_is_refused_without_a_raw_rclpy_warning():
    name = 'qos_overrides./dragon/contacts.publisher.depth'
    proc = RosProcess('dragon_collision', 'collision_node', '-p', name + ':=0')
    code, output = proc.wait(liveness_s(0.3))
    assert code == 2, output
    assert 'depth must be >= 1' in output and 'UserWarning' not in output, output


def test_an_override_that_matches_no_endpoint_is_named_with_the_valid_ones(ros_node):
    """A misspelt topic or a policy rclpy cannot override (durability) would be ignored."""
    proc = RosProcess('dragon_collision', 'collision_node', '-p',
                      'qos_overrides./dragon/handle_posez.subscription.depth:=5', '-p',
                      'qos_overrides./dragon/contacts.publisher.durability:=volatile',
                      namespace='/dragon')
    warned = ["parameter override '%s' is not a parameter" % name
              for name in ('qos_overrides./dragon/handle_posez.subscription.depth',
                           'qos_overrides./dragon/contacts.publisher.durability')]
    try:
        # One warning line each, printed one after the other: wait for both (a loaded machine
        # let the test read the output between the two).
        assert wait_for(lambda: all(line in proc.output() for line in warned),
                        liveness_s(0.3)), proc.output()
        output = proc.output()
        assert output.count('the qos_overrides of this node') >= 2, output
        assert 'qos_overrides./dragon/handle_poses.subscription.depth' in output, output
    finally:
        proc.stop()


def test_a_stranger_with_incompatible_qos_is_an_error_on_diagnostics(ros_node):
    """A best-effort publisher meets the collision node's reliable reader: nothing flows."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseArray
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    node, executor = ros_node
    proc = RosProcess('dragon_collision', 'collision_node', namespace='/qos_stranger')
    errors = []
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda a: errors.extend(
        s.message for s in a.status if s.name == 'collision: qos' and s.level == b'\x02'), 10)
    node.create_publisher(PoseArray, '/qos_stranger/handle_poses',
                          QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    try:
        assert wait_for(lambda: errors, liveness_s(0.5), executor), proc.output()
        assert 'the subscription of /qos_stranger/handle_poses met an endpoint with ' \
            'incompatible QoS (RELIABILITY' in errors[-1], errors[-1]
        assert proc.popen.poll() is None, proc.output()
    finally:
        proc.stop()
