"""The direct CDR encoders produce exactly the messages rclpy's own serializer would."""

from dragon_ros.cdr import CdrError, decode_path_points, decode_pose_array, decode_state_time
from dragon_ros.cdr import encode_dragon_state, encode_marker_array, encode_path
from dragon_ros.cdr import encode_pose_array
from dragon_ros.cdr import yaw_to_quaternions
import numpy as np
import pytest

rclpy_serialization = pytest.importorskip('rclpy.serialization')
geometry_msgs = pytest.importorskip('geometry_msgs.msg')
dragon_msgs = pytest.importorskip('dragon_msgs.msg')
visualization_msgs = pytest.importorskip('visualization_msgs.msg')


def _pose_array(sec, nanosec, frame_id, positions, yaw):
    msg = geometry_msgs.PoseArray()
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = frame_id
    for (x, y), angle in zip(positions.tolist(), yaw.tolist()):
        pose = geometry_msgs.Pose()
        pose.position.x, pose.position.y = x, y
        # Independent of the encoder's helper: the half-angle formula written out here.
        pose.orientation.z, pose.orientation.w = np.sin(angle / 2), np.cos(angle / 2)
        msg.poses.append(pose)
    return msg


@pytest.mark.parametrize('count,frame_id', [(0, ''), (1, 'a'), (3, 'abcdefg'), (224, 'dragon')])
def test_pose_array_round_trips_through_rclpy(count, frame_id):
    rng = np.random.default_rng(count)
    positions, yaw = rng.normal(size=(count, 2)) * 10, rng.uniform(-np.pi, np.pi, count)
    expected = _pose_array(12, 345, frame_id, positions, yaw)
    encoded = encode_pose_array(12, 345, frame_id, positions, yaw)
    assert rclpy_serialization.deserialize_message(encoded, geometry_msgs.PoseArray) == expected
    assert len(encoded) == len(rclpy_serialization.serialize_message(expected))
    sec, nanosec, got_id, got_pos, got_quat = decode_pose_array(
        rclpy_serialization.serialize_message(expected))
    assert (sec, nanosec, got_id) == (12, 345, frame_id)
    np.testing.assert_array_equal(got_pos[:, :2], positions)
    np.testing.assert_allclose(got_quat, yaw_to_quaternions(yaw), atol=1e-15)


@pytest.mark.parametrize('count', [1, 5, 224])
def test_dragon_state_round_trips_through_rclpy(count):
    rng = np.random.default_rng(count)
    positions, yaw = rng.normal(size=(count, 2)), rng.uniform(-np.pi, np.pi, count)
    velocities = rng.normal(size=(count, 2))
    speeds = np.hypot(velocities[:, 0], velocities[:, 1])
    segments = rng.integers(0, 4, count)
    expected = dragon_msgs.DragonState()
    expected.header = _pose_array(7, 8, 'dragon', positions, yaw).header
    expected.scenario_time = -12.25
    expected.handles = _pose_array(7, 8, 'dragon', positions, yaw).poses
    expected.velocities = [geometry_msgs.Vector3(x=a, y=b) for a, b in velocities.tolist()]
    expected.speeds = speeds.tolist()
    expected.segments = segments.astype(np.uint8).tolist()
    encoded = encode_dragon_state(7, 8, 'dragon', -12.25, positions, yaw, velocities, speeds,
                                  segments)
    assert rclpy_serialization.deserialize_message(encoded, dragon_msgs.DragonState) == expected
    assert decode_state_time(encoded) == (7, 8, -12.25)


@pytest.mark.parametrize('data', [b'', b'\x00\x01\x00\x00', b'\x01\x00\x00\x00' + bytes(40),
                                  b'\x00\x01\x00\x00' + bytes(8) + b'\xff\xff\x00\x00'])
def test_malformed_bytes_are_refused(data):
    with pytest.raises(CdrError):
        decode_pose_array(data)


def test_truncated_pose_array_is_refused():
    encoded = encode_pose_array(1, 2, 'dragon', np.zeros((224, 2)), np.zeros(224))
    with pytest.raises(CdrError, match='poses need'):
        decode_pose_array(encoded[:-1])


def _markers(sec, nanosec, frame_id, ns, centers, yaw, scales, colors):
    """Build the MarkerArray field by field with rosidl (the encoder's independent reference)."""
    array = visualization_msgs.MarkerArray()
    rows = zip(centers.tolist(), yaw.tolist(), scales.tolist(), colors.tolist())
    for k, ((x, y), angle, scale, color) in enumerate(rows):
        marker = visualization_msgs.Marker(ns=ns, id=k, type=visualization_msgs.Marker.CUBE,
                                           action=visualization_msgs.Marker.ADD)
        marker.header.stamp.sec, marker.header.stamp.nanosec = sec, nanosec
        marker.header.frame_id = frame_id
        marker.pose.position.x, marker.pose.position.y = x, y
        marker.pose.orientation.z, marker.pose.orientation.w = np.sin(angle / 2), np.cos(angle / 2)
        marker.scale.x, marker.scale.y, marker.scale.z = scale
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = color
        array.markers.append(marker)
    return array


@pytest.mark.parametrize('count,frame_id,ns', [(0, '', ''), (1, 'a', 'b'), (3, 'dragon', 'abc'),
                                               (223, 'dragon', 'benches')])
def test_marker_array_round_trips_through_rclpy(count, frame_id, ns):
    rng = np.random.default_rng(count)
    centers, yaw = rng.normal(size=(count, 2)) * 10, rng.uniform(-np.pi, np.pi, count)
    scales = rng.uniform(0.01, 4.0, size=(count, 3))
    # float32 colours: values a float32 holds exactly, so the comparison is exact.
    colors = rng.integers(0, 256, size=(count, 4)) / 256.0
    expected = _markers(3, 4, frame_id, ns, centers, yaw, scales, colors)
    encoded = encode_marker_array(3, 4, frame_id, ns, visualization_msgs.Marker.CUBE, centers,
                                  yaw, scales, colors)
    got = rclpy_serialization.deserialize_message(encoded, visualization_msgs.MarkerArray)
    assert got == expected
    assert len(encoded) == len(rclpy_serialization.serialize_message(expected))


def _path(top_frame, frames, points):
    """Build a nav_msgs/Path with rclpy's types: pose k in frame ``frames[k]`` at points[k]."""
    from nav_msgs.msg import Path
    msg = Path()
    msg.header.frame_id = top_frame
    for frame, (x, y) in zip(frames, points.tolist()):
        pose = geometry_msgs.PoseStamped()
        pose.header.frame_id, pose.header.stamp.sec = frame, 7
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, 1.5
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


@pytest.mark.parametrize('top_frame', ['', 'm', 'map', 'odom_frame'])
@pytest.mark.parametrize('frames', [[], [''], ['map'], [''] * 5, ['map'] * 300, ['odom'] * 7,
                                    ['a', 'bb', 'ccc', '', 'map', 'a' * 13],
                                    ['map'] * 4 + ['odom'] + ['map'] * 3])
def test_path_points_equal_rclpy_deserialisation(top_frame, frames):
    """Fixed-stride and pose-by-pose layouts; every frame_id length modulo 8 on both sides."""
    from nav_msgs.msg import Path
    from dragon_ros.cdr import decode_path_points
    points = np.random.default_rng(len(frames)).normal(size=(len(frames), 2)) * 1e3
    data = rclpy_serialization.serialize_message(_path(top_frame, frames, points))
    expected = [(p.pose.position.x, p.pose.position.y)
                for p in rclpy_serialization.deserialize_message(data, Path).poses]
    got = decode_path_points(data)
    assert got.shape == (len(frames), 2)
    np.testing.assert_array_equal(got, np.array(expected, dtype=float).reshape(-1, 2))


def test_malformed_path_bytes_are_refused():
    from dragon_ros.cdr import decode_path_points
    points = np.arange(20.0).reshape(10, 2)
    data = rclpy_serialization.serialize_message(_path('map', ['map'] * 10, points))
    for cut in (3, 10, 20, 40, len(data) - 1):
        with pytest.raises(CdrError):
            decode_path_points(data[:cut])
    with pytest.raises(CdrError, match='little-endian'):
        decode_path_points(b'\x00\x00' + data[2:])    # big-endian CDR: left to rclpy
    huge = bytearray(data)
    huge[4 + 12 + 4:4 + 12 + 8] = (2 ** 31).to_bytes(4, 'little')   # the pose count
    with pytest.raises(CdrError, match='cannot fit'):
        decode_path_points(bytes(huge))


@pytest.mark.parametrize('count,frame_id', [(0, ''), (1, 'a'), (2, 'dragon'), (5, 'abcdefgh'),
                                            (1000, 'map_frame_12')])
def test_a_route_path_round_trips_through_rclpy(count, frame_id):
    """encode_path: what rclpy builds pose by pose, every frame length's padding included."""
    from nav_msgs.msg import Path
    xy = np.random.default_rng(count).normal(size=(count, 2)) * 50
    expected = Path()
    expected.header.frame_id, expected.header.stamp.sec = frame_id, 7
    expected.header.stamp.nanosec = 8
    for x, y in xy.tolist():
        pose = geometry_msgs.PoseStamped()
        pose.header = expected.header
        pose.pose.position.x, pose.pose.position.y, pose.pose.orientation.w = x, y, 1.0
        expected.poses.append(pose)
    encoded = encode_path(7, 8, frame_id, xy)
    assert rclpy_serialization.deserialize_message(encoded, Path) == expected
    assert len(encoded) == len(rclpy_serialization.serialize_message(expected))
    np.testing.assert_array_equal(decode_path_points(encoded).reshape(-1, 2), xy)
