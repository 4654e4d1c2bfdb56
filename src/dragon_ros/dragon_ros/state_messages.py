"""Conversions between the kinematics core's arrays and ROS messages (DragonState, MarkerArray)."""

import array

from dragon_msgs.msg import DragonState
from geometry_msgs.msg import Pose, Vector3
import numpy as np

from .cdr import encode_marker_array, yaw_to_quaternions

BENCH_HEIGHT_M = 0.05
CUBE = 1  # visualization_msgs/Marker.CUBE
HEAD_RGBA = (0.85, 0.1, 0.1, 1.0)
BODY_RGBA = (0.95, 0.75, 0.2, 1.0)


def handle_yaw(positions):
    """
    Yaw (rad) for each handle: that of the bench starting at it, the last handle the tail's.

    positions: (H, 2) handle centres (m). A bench's yaw is the direction from its rear handle to
    its front handle, i.e. the direction the dragon travels along it.
    """
    forward = positions[:-1] - positions[1:]
    yaw = np.empty(positions.shape[0])
    yaw[:-1] = np.arctan2(forward[:, 1], forward[:, 0])
    yaw[-1] = yaw[-2] if positions.shape[0] > 1 else 0.0
    return yaw


def state_to_msg(state, index, frame_id, stamp):
    """Build the DragonState message for time ``index`` of a core ChainState."""
    msg = DragonState()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.scenario_time = float(state.times[index])
    positions = state.positions[:, index, :]
    quats = yaw_to_quaternions(handle_yaw(positions))
    handles = []
    for (x, y), (_, _, qz, qw) in zip(positions.tolist(), quats.tolist()):
        pose = Pose()
        pose.position.x, pose.position.y = x, y
        pose.orientation.z, pose.orientation.w = qz, qw
        handles.append(pose)
    msg.handles = handles
    msg.velocities = [Vector3(x=vx, y=vy) for vx, vy in state.velocities[:, index, :].tolist()]
    msg.speeds = state.speeds[:, index].astype(float).tolist()
    msg.segments = state.segments[:, index].astype(np.uint8).tolist()
    return msg


def bench_markers(positions, geometry, frame_id, sec, nanosec):
    """
    Serialize the bench MarkerArray: one CUBE per bench at its true size, head in red.

    positions: (H, 2) handle centres (m). Returns CDR bytes (written straight from the arrays:
    building 223 rosidl Markers cost tens of milliseconds per array).
    """
    centers = 0.5 * (positions[:-1] + positions[1:])
    forward = positions[:-1] - positions[1:]
    count = centers.shape[0]
    scales = np.empty((count, 3))
    scales[:, 0] = geometry.bench_lengths()
    scales[:, 1] = geometry.width
    scales[:, 2] = BENCH_HEIGHT_M
    colors = np.tile(BODY_RGBA, (count, 1))
    colors[0] = HEAD_RGBA
    return encode_marker_array(sec, nanosec, frame_id, 'benches', CUBE, centers,
                               np.arctan2(forward[:, 1], forward[:, 0]), scales, colors)


def _doubles(values):
    """Return an array.array('d') of ``values`` (row-major), filled as one block of bytes."""
    return array.array('d', np.ascontiguousarray(values, dtype='<f8').tobytes())


def state_table(state, response):
    """
    Fill a GetStateTable response from a core ChainState: flat handle-major float64 arrays.

    The value of handle k at time j sits at index k * len(times) + j (the contest tables' rows
    are handles, their columns times). The arrays go in as array.array blocks: rosidl would
    otherwise copy a numpy array element by element.
    """
    forward = state.positions[:-1] - state.positions[1:]
    yaw = np.empty(state.positions.shape[:2])
    yaw[:-1] = np.arctan2(forward[..., 1], forward[..., 0])
    yaw[-1] = yaw[-2]
    response.times = _doubles(state.times)
    response.handle_count = int(state.positions.shape[0])
    response.x = _doubles(state.positions[:, :, 0])
    response.y = _doubles(state.positions[:, :, 1])
    response.yaw = _doubles(yaw)
    response.vx = _doubles(state.velocities[:, :, 0])
    response.vy = _doubles(state.velocities[:, :, 1])
    response.speed = _doubles(state.speeds)
    response.segments = array.array('B', np.ascontiguousarray(state.segments, dtype=np.uint8)
                                    .tobytes())
    return response
