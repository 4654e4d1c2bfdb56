"""
Direct CDR encoding of the hot-path messages: PoseArray, DragonState, MarkerArray, a route's Path.

A played route's nav_msgs/Path (``encode_path``) is one block of bytes per pose, not objects.

Decoding too, where rclpy's objects cost more than the message is worth: the collision node's
PoseArray frames, and a ``nav_msgs/Path``'s positions (``decode_path_points``: rclpy took 1.6 s
to build the 100,000 PoseStamped objects of a long path, holding the GIL, which stalled the
kinematics node's stream; the bytes are read in milliseconds).

Building 224 rosidl Pose objects field by field costs milliseconds per frame in Python; writing the
serialized form straight from numpy arrays costs microseconds, and rclpy publishes serialized
bytes as they are (``Publisher.publish(bytes)``). The layout is classic little-endian CDR as ROS 2
uses it: a 4-byte encapsulation header, then every primitive aligned to its own size counted from
the end of that header. Tests check the bytes against ``rclpy.serialization`` round trips.

This module is pure numpy: no rclpy.
"""

import struct

import numpy as np

_ENCAPSULATION = b'\x00\x01\x00\x00'  # CDR, little endian


class CdrError(ValueError):
    """Raised when bytes are not a well-formed message of the expected type."""


def _pad(offset, alignment):
    return (-offset) % alignment


class _Writer:
    """Appends CDR primitives with alignment counted from the end of the encapsulation header."""

    def __init__(self):
        self.parts = [_ENCAPSULATION]
        self.offset = 0

    def _align(self, alignment):
        pad = _pad(self.offset, alignment)
        if pad:
            self.parts.append(b'\x00' * pad)
            self.offset += pad

    def raw(self, data, alignment):
        self._align(alignment)
        self.parts.append(data)
        self.offset += len(data)

    def uint32(self, value):
        self.raw(struct.pack('<I', value), 4)

    def string(self, text):
        encoded = text.encode('utf-8') + b'\x00'
        self.uint32(len(encoded))
        self.raw(encoded, 1)

    def header(self, sec, nanosec, frame_id):
        self.raw(struct.pack('<iI', sec, nanosec), 4)
        self.string(frame_id)

    def float64_sequence(self, values):
        """Append a sequence of float64 (or of structs of float64 only), flattened row-major."""
        values = np.ascontiguousarray(values, dtype='<f8')
        count = values.shape[0] if values.ndim else 1
        self.uint32(count)
        if values.size:
            self.raw(values.tobytes(), 8)

    def getvalue(self):
        return b''.join(self.parts)


def yaw_to_quaternions(yaw):
    """Quaternions (x, y, z, w) of rotations by ``yaw`` (rad) about +z; shape (N, 4)."""
    half = 0.5 * np.asarray(yaw, dtype=float)
    quat = np.zeros(half.shape + (4,))
    quat[..., 2] = np.sin(half)
    quat[..., 3] = np.cos(half)
    return quat


def _poses(positions, yaw):
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 2 or positions.shape[1] not in (2, 3):
        raise ValueError('positions must have shape (N, 2) or (N, 3), got %s' % (positions.shape,))
    yaw = np.asarray(yaw, dtype=float)
    if yaw.shape != (positions.shape[0],):
        raise ValueError('yaw must have shape (%d,), got %s' % (positions.shape[0], yaw.shape))
    poses = np.zeros((positions.shape[0], 7))
    poses[:, :positions.shape[1]] = positions
    poses[:, 3:] = yaw_to_quaternions(yaw)
    return poses


def encode_pose_array(sec, nanosec, frame_id, positions, yaw):
    """
    Serialize a geometry_msgs/PoseArray.

    positions: (N, 2) or (N, 3) metres; yaw: (N,) rad about +z; sec/nanosec: the header stamp.
    Returns the CDR bytes rclpy would produce for the same message.
    """
    writer = _Writer()
    writer.header(int(sec), int(nanosec), frame_id)
    writer.float64_sequence(_poses(positions, yaw))
    return writer.getvalue()


def encode_dragon_state(sec, nanosec, frame_id, scenario_time, positions, yaw, velocities, speeds,
                        segments):
    """
    Serialize a dragon_msgs/DragonState.

    positions (N, 2|3) m, yaw (N,) rad, velocities (N, 2|3) m/s, speeds (N,) m/s,
    segments (N,) uint8.
    """
    poses = _poses(positions, yaw)
    count = poses.shape[0]
    velocities = np.asarray(velocities, dtype=float)
    vel3 = np.zeros((count, 3))
    vel3[:, :velocities.shape[1]] = velocities
    speeds = np.asarray(speeds, dtype=float).reshape(count)
    segments = np.asarray(segments).reshape(count).astype(np.uint8)
    writer = _Writer()
    writer.header(int(sec), int(nanosec), frame_id)
    writer.raw(struct.pack('<d', float(scenario_time)), 8)
    writer.float64_sequence(poses)
    writer.float64_sequence(vel3)
    writer.float64_sequence(speeds)
    writer.uint32(count)
    writer.raw(segments.tobytes(), 1)
    return writer.getvalue()


def encode_path(sec, nanosec, frame_id, xy):
    """
    Serialize a nav_msgs/Path of the points ``xy`` (N, 2) m, every pose stamped as the header.

    Orientations are identity. After the first pose every PoseStamped starts 8-aligned, so all
    but the first are the same header bytes and 7 float64: written as one numpy block.
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    poses = np.zeros((xy.shape[0], 7))
    poses[:, :2], poses[:, 6] = xy, 1.0
    writer = _Writer()
    writer.header(int(sec), int(nanosec), frame_id)
    writer.uint32(xy.shape[0])
    if xy.shape[0] == 0:
        return writer.getvalue()
    writer.header(int(sec), int(nanosec), frame_id)
    writer.raw(poses[0].astype('<f8').tobytes(), 8)
    later = _Writer()     # each later pose starts 8-aligned, as a fresh writer does
    later.header(int(sec), int(nanosec), frame_id)
    later._align(8)
    head = later.getvalue()[len(_ENCAPSULATION):]
    block = np.empty((xy.shape[0] - 1, len(head) + 56), dtype=np.uint8)
    block[:, :len(head)] = np.frombuffer(head, dtype=np.uint8)
    block[:, len(head):] = poses[1:].astype('<f8').view(np.uint8).reshape(-1, 56)
    writer.parts.append(block.tobytes())
    return writer.getvalue()


# The fields of one visualization_msgs/Marker after its pose: scale (3 float64), color (4
# float32), lifetime (int32 + uint32), frame_locked, then empty points, colors, texture_resource,
# texture (a CompressedImage with an empty header stamp/frame, format and data), uv_coordinates,
# text, mesh_resource, mesh_file (filename, data) and mesh_use_embedded_materials.
_MARKER_ADD = 0


def _marker(writer, header, ns, marker_id, marker_type, pose, scale, color):
    writer.header(*header)
    writer.string(ns)
    writer.raw(struct.pack('<iii', marker_id, marker_type, _MARKER_ADD), 4)
    writer.raw(struct.pack('<10d', *pose, *scale), 8)
    writer.raw(struct.pack('<4fiI?', *color, 0, 0, False), 4)
    writer.uint32(0)                # points
    writer.uint32(0)                # colors
    writer.string('')               # texture_resource
    writer.header(0, 0, '')         # texture.header
    writer.string('')               # texture.format
    writer.uint32(0)                # texture.data
    writer.uint32(0)                # uv_coordinates
    writer.string('')               # text
    writer.string('')               # mesh_resource
    writer.string('')               # mesh_file.filename
    writer.uint32(0)                # mesh_file.data
    writer.raw(b'\x00', 1)          # mesh_use_embedded_materials


def encode_marker_array(sec, nanosec, frame_id, ns, marker_type, centers, yaw, scales, colors):
    """
    Serialize a visualization_msgs/MarkerArray of N ADD markers with ids 0 .. N-1.

    centers (N, 2|3) m, yaw (N,) rad about +z, scales (N, 3) m, colors (N, 4) RGBA in [0, 1];
    ``marker_type`` is a Marker type constant (1 = CUBE). Every other field is left at its
    default (no lifetime, no points, colors, texture, text or mesh).
    """
    poses = _poses(centers, yaw)
    count = poses.shape[0]
    scales = np.asarray(scales, dtype=float).reshape(count, 3)
    colors = np.asarray(colors, dtype=float).reshape(count, 4)
    writer = _Writer()
    writer.uint32(count)
    header = (int(sec), int(nanosec), frame_id)
    for k, (pose, scale, color) in enumerate(zip(poses.tolist(), scales.tolist(),
                                                 colors.tolist())):
        _marker(writer, header, ns, k, int(marker_type), pose, scale, color)
    return writer.getvalue()


def _header(data):
    """Return (body, sec, nanosec, frame_id, offset after it) of bytes that open with a Header."""
    data = bytes(data)
    if len(data) < 4 + 12 or data[:4] != _ENCAPSULATION:
        raise CdrError('not a little-endian CDR message (%d bytes)' % len(data))
    body = memoryview(data)[4:]
    sec, nanosec, length = struct.unpack_from('<iII', body, 0)
    offset = 12
    if length < 1 or offset + length > len(body):
        raise CdrError('frame_id length %d does not fit in %d bytes' % (length, len(body)))
    raw_id = bytes(body[offset:offset + length])
    if raw_id[-1:] != b'\x00':
        raise CdrError('frame_id is not null-terminated')
    try:
        frame_id = raw_id[:-1].decode('utf-8')
    except UnicodeDecodeError as error:
        raise CdrError('frame_id is not UTF-8: %s' % error) from None
    return body, sec, nanosec, frame_id, offset + length


def header_frame_id(data):
    """
    Return the ``header.frame_id`` (str) of serialized bytes of a message opening with a Header.

    PoseArray, Path and the other stamped messages; raises CdrError as ``decode_pose_array``.

    >>> from rclpy.serialization import serialize_message
    >>> from nav_msgs.msg import Path
    >>> path = Path()
    >>> path.header.frame_id = 'map'
    >>> header_frame_id(serialize_message(path))
    'map'

    """
    return _header(data)[3]


def decode_pose_array(data):
    """
    Parse serialized geometry_msgs/PoseArray bytes.

    Returns (sec, nanosec, frame_id, positions (N, 3) m, quaternions (N, 4) as x, y, z, w).
    Raises CdrError when the bytes are truncated, not little-endian CDR, or inconsistent.
    """
    body, sec, nanosec, frame_id, offset = _header(data)
    offset += _pad(offset, 4)
    if offset + 4 > len(body):
        raise CdrError('truncated before the pose count')
    (count,) = struct.unpack_from('<I', body, offset)
    offset += 4
    if count:
        offset += _pad(offset, 8)
    end = offset + 56 * count
    if end > len(body):
        raise CdrError('%d poses need %d bytes, message has %d' % (count, end, len(body)))
    poses = np.frombuffer(body, dtype='<f8', count=7 * count, offset=offset).reshape(count, 7)
    return sec, nanosec, frame_id, poses[:, :3].copy(), poses[:, 3:].copy()


def decode_state_time(data):
    """
    Read (sec, nanosec, scenario_time) from serialized dragon_msgs/DragonState bytes.

    Only the header and the scenario time are parsed. Raises CdrError on malformed bytes.
    """
    data = bytes(data)
    if len(data) < 4 + 12 or data[:4] != _ENCAPSULATION:
        raise CdrError('not a little-endian CDR message (%d bytes)' % len(data))
    body = memoryview(data)[4:]
    sec, nanosec, length = struct.unpack_from('<iII', body, 0)
    offset = 12 + length
    offset += _pad(offset, 8)
    if offset + 8 > len(body):
        raise CdrError('truncated before the scenario time')
    (scenario_time,) = struct.unpack_from('<d', body, offset)
    return sec, nanosec, scenario_time


def _string_end(body, offset, what):
    """Return the offset after the CDR string at ``offset`` (length, bytes, NUL); CdrError."""
    if offset + 4 > len(body):
        raise CdrError('truncated before the %s' % what)
    (length,) = struct.unpack_from('<I', body, offset)
    end = offset + 4 + length
    if length < 1 or end > len(body) or body[end - 1] != 0:
        raise CdrError('%s of length %d does not fit in %d bytes' % (what, length, len(body)))
    return end


def _pose_offsets(body, count, first):
    """Return the offsets of the ``count`` poses (each after its PoseStamped header)."""
    offsets = np.empty(count, dtype=np.int64)
    offset = first
    for k in range(count):
        offset += _pad(offset, 4)
        offset = _string_end(body, offset + 8, 'frame_id of pose %d' % k)
        offset += _pad(offset, 8)
        offsets[k] = offset
        offset += 56
    if offset > len(body):
        raise CdrError('%d poses do not fit in %d bytes' % (count, len(body)))
    return offsets


def decode_path_points(data):
    """
    Return the (N, 2) x, y (m) of the poses of serialized nav_msgs/Path bytes.

    Poses whose headers all carry frame_ids of one length (the usual case: one frame, or none)
    are read as one strided array; others pose by pose. Raises CdrError on truncated or
    malformed bytes, or bytes that are not little-endian CDR (decode those with rclpy).

    Examples
    --------
    >>> from rclpy.serialization import serialize_message
    >>> from nav_msgs.msg import Path
    >>> from geometry_msgs.msg import PoseStamped
    >>> path = Path(poses=[PoseStamped(), PoseStamped()])
    >>> path.poses[1].pose.position.x = 3.0
    >>> decode_path_points(serialize_message(path)).tolist()
    [[0.0, 0.0], [3.0, 0.0]]

    """
    data = bytes(data)
    if len(data) < 4 + 12 or data[:4] != _ENCAPSULATION:
        raise CdrError('not a little-endian CDR message (%d bytes)' % len(data))
    body = memoryview(data)[4:]
    offset = _string_end(body, 8, 'frame_id')
    offset += _pad(offset, 4)
    if offset + 4 > len(body):
        raise CdrError('truncated before the pose count')
    (count,) = struct.unpack_from('<I', body, offset)
    offset += 4
    if count > (len(body) - offset) // 64:   # each PoseStamped takes at least 64 bytes
        raise CdrError('%d poses cannot fit in %d bytes' % (count, len(body)))
    if count == 0:
        return np.empty((0, 2))
    first = _pose_offsets(body, 1, offset)[0]
    # Poses 1.. start 8-aligned; with equal frame_id lengths they are a fixed stride apart.
    start = int(first) + 56
    (length,) = struct.unpack_from('<I', body, start + 8) if start + 12 <= len(body) else (0,)
    head = 12 + length + _pad(12 + length, 8)
    stride = head + 56
    if length >= 1 and start + (count - 1) * stride <= len(body):
        lengths = np.ndarray((count - 1,), dtype='<u4', buffer=body, offset=start + 8,
                             strides=(stride,))
        nuls = np.ndarray((count - 1,), dtype=np.uint8, buffer=body,
                          offset=start + 12 + length - 1, strides=(stride,))
        if np.all(lengths == length) and not nuls.any():
            rest = np.ndarray((count - 1, 2), dtype='<f8', buffer=body, offset=start + head,
                              strides=(stride, 8))
            first_xy = np.frombuffer(body, dtype='<f8', count=2, offset=int(first))
            return np.vstack((first_xy, rest))
    return np.array([struct.unpack_from('<2d', body, int(o))
                     for o in _pose_offsets(body, count, offset)], dtype=float)
