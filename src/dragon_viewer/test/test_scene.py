"""The page's scene and the contact layer, fed with messages serialized by rclpy (not by us)."""

import json
import math
import os

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time
from dragon_msgs.msg import BenchContact, ContactArray, DragonState
from dragon_viewer.contact_markers import contact_marker_array, CONTACT_RED
from dragon_viewer.layout import layout_json
from dragon_viewer.scene import CONTACTS_TYPE, Scene, STATE_TYPE
from dragon_viewer.topics import make_typestore
from geometry_msgs.msg import Pose
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import Marker, MarkerArray

H = 224


@pytest.fixture(scope='module')
def typestore():
    share = get_package_share_directory('dragon_msgs')
    return make_typestore([('dragon_msgs', os.path.join(share, 'msg'))])


def state_bytes(t, positions, head_speed):
    msg = DragonState(scenario_time=t)
    msg.handles = [Pose() for _ in range(len(positions))]
    for pose, (x, y) in zip(msg.handles, positions):
        pose.position.x, pose.position.y = float(x), float(y)
    msg.speeds = [head_speed] + [1.0] * (len(positions) - 1)
    msg.segments = [0] * len(positions)
    return serialize_message(msg)


def contacts_bytes(t, pairs, clearance):
    msg = ContactArray(scenario_time=t, min_clearance=clearance)
    msg.contacts = [BenchContact(bench_a=a, bench_b=b, depth=0.01) for a, b in pairs]
    return serialize_message(msg)


def spiral(n=H):
    theta = np.linspace(32 * math.pi, 20 * math.pi, n)
    r = 0.55 * theta / (2 * math.pi)
    return np.column_stack([r * np.cos(theta), r * np.sin(theta)])


def test_no_data_until_the_graph_is_up_and_a_state_came(typestore):
    scene = Scene(typestore, 0.3, 0.275)
    scene.put(STATE_TYPE, state_bytes(1.0, spiral(), 1.0))
    assert json.loads(scene.snapshot()[1]) == {'live': False}   # graph not seen up yet
    scene.set_graph_up(True)
    assert json.loads(scene.snapshot()[1])['live'] is True
    scene.set_graph_up(False)
    assert json.loads(scene.snapshot()[1]) == {'live': False}
    scene.set_graph_up(True)   # back up: the old frame is forgotten, no stale picture
    assert json.loads(scene.snapshot()[1]) == {'live': False}


def test_frame_carries_positions_time_speed_and_contacts(typestore):
    scene = Scene(typestore, 0.3, 0.275)
    scene.set_graph_up(True)
    positions = spiral()
    scene.put(STATE_TYPE, state_bytes(412.5, positions, 1.25))
    scene.put(CONTACTS_TYPE, contacts_bytes(412.4, [(0, 8)], -0.002))
    seq, text = scene.snapshot()
    frame = json.loads(text)
    assert frame['t'] == 412.5 and frame['head_speed'] == 1.25
    np.testing.assert_allclose(np.reshape(frame['handles'], (-1, 2)), positions, atol=5e-5)
    assert frame['contacts'] == [[0, 8]]
    assert frame['min_clearance'] == -0.002 and frame['contacts_t'] == 412.4
    assert frame['width'] == 0.3 and frame['hole_offset'] == 0.275
    assert scene.snapshot() == (seq, text)   # unchanged: the cached text, same number


def test_garbage_keeps_the_last_good_frame(typestore):
    scene = Scene(typestore, 0.3, 0.275)
    scene.set_graph_up(True)
    scene.put(STATE_TYPE, state_bytes(5.0, spiral(), 1.0))
    assert json.loads(scene.snapshot()[1])['t'] == 5.0
    scene.put(STATE_TYPE, b'\x00\x01\x00\x00garbage')
    assert json.loads(scene.snapshot()[1])['t'] == 5.0
    assert scene.decode_errors == 1
    with pytest.raises(ValueError):
        scene.put('geometry_msgs/msg/PoseArray', b'')
    with pytest.raises(ValueError):
        scene.pairs(b'\x00\x01')


def test_contact_layer_marks_exactly_the_touching_benches():
    positions = spiral()
    lengths = np.full(H - 1, 2.2)
    lengths[0] = 3.41
    data = contact_marker_array(positions, [(0, 8), (500, 2)], lengths, 0.3, 'dragon',
                                Time(sec=3, nanosec=4))
    markers = deserialize_message(data, MarkerArray).markers
    assert markers[0].action == Marker.DELETEALL
    assert [m.id for m in markers[1:]] == [0, 8]   # bench 500 does not exist: ignored
    for m in markers[1:]:
        k = m.id
        np.testing.assert_allclose([m.pose.position.x, m.pose.position.y],
                                   (positions[k] + positions[k + 1]) / 2)
        yaw = 2 * math.atan2(m.pose.orientation.z, m.pose.orientation.w)
        d = positions[k] - positions[k + 1]
        assert math.isclose(math.cos(yaw), d[0] / np.hypot(*d), abs_tol=1e-12)
        assert math.isclose(math.sin(yaw), d[1] / np.hypot(*d), abs_tol=1e-12)
        assert m.scale.x == lengths[k] and m.type == Marker.CUBE
        assert (m.color.r, m.color.g, m.color.b, m.color.a) == pytest.approx(CONTACT_RED)
        assert m.header.frame_id == 'dragon' and m.header.stamp.sec == 3
    cleared = deserialize_message(contact_marker_array(positions, [], lengths, 0.3, 'dragon',
                                                       Time()), MarkerArray).markers
    assert [m.action for m in cleared] == [Marker.DELETEALL]


def test_shipped_layout_is_the_generated_one():
    path = os.path.join(get_package_share_directory('dragon_viewer'), 'layouts', 'dragon.json')
    with open(path) as stream:
        shipped = stream.read()
    assert shipped == layout_json('/dragon')
    topics = json.loads(shipped)['content']['items'][0]['content']['config']['topics']
    assert {'/dragon/kinematics/markers', '/dragon/viewer/contact_markers'} <= set(topics)
