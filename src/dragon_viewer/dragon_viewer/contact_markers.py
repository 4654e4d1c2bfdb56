"""
The Foxglove marker layer that turns the touching pair red: one MarkerArray per contact frame.

The kinematics node's ``~/markers`` draw every bench (head red, the others yellow) but know
nothing of contacts; this layer draws a red box over each bench that touches another, slightly
taller than the bench boxes so it shows on top, after a DELETEALL so that boxes of a pair that
no longer touches disappear. Built as rosidl messages and serialized by ``rclpy.serialization``
(the ``cdr`` a Foxglove channel carries); no node here.
"""

import numpy as np
from rclpy.serialization import serialize_message
from visualization_msgs.msg import Marker, MarkerArray

__all__ = ['contact_marker_array', 'CONTACT_RED', 'NAMESPACE']

NAMESPACE = 'contacts'
CONTACT_RED = (0.9, 0.05, 0.05, 1.0)
BOX_HEIGHT_M = 0.12   # the kinematics boxes are 0.05 m high: these stand above them


def contact_marker_array(positions, pairs, bench_lengths, width, frame_id, stamp):
    """
    Return the serialized MarkerArray (bytes) of the touching benches of one frame.

    positions: (H, 2|3) handle centres (m); pairs: iterable of (bench_a, bench_b); bench_lengths:
    (H - 1,) m; width: bench width (m); stamp: builtin_interfaces/Time. Bench k spans handles
    k and k + 1. A pair naming a bench outside the chain is ignored (foreign contacts).
    """
    positions = np.asarray(positions, dtype=float)[:, :2]
    count = positions.shape[0] - 1
    benches = sorted({int(k) for pair in pairs
                      if all(0 <= int(j) < count for j in pair) for k in pair})
    clear = Marker(action=Marker.DELETEALL, ns=NAMESPACE)
    clear.header.frame_id, clear.header.stamp = frame_id, stamp
    markers = [clear]
    for k in benches:
        front, rear = positions[k], positions[k + 1]
        yaw = float(np.arctan2(*(front - rear)[::-1]))
        marker = Marker(ns=NAMESPACE, id=k, type=Marker.CUBE, action=Marker.ADD)
        marker.header.frame_id, marker.header.stamp = frame_id, stamp
        center = 0.5 * (front + rear)
        marker.pose.position.x, marker.pose.position.y = float(center[0]), float(center[1])
        marker.pose.position.z = 0.5 * BOX_HEIGHT_M
        marker.pose.orientation.z, marker.pose.orientation.w = np.sin(0.5 * yaw), np.cos(0.5 * yaw)
        marker.scale.x, marker.scale.y = float(bench_lengths[k]), float(width) * 1.05
        marker.scale.z = BOX_HEIGHT_M
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = CONTACT_RED
        markers.append(marker)
    return serialize_message(MarkerArray(markers=markers))
