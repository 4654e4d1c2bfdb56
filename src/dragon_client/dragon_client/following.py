"""
Following the dragon: a path published on ``<ns>/path``, the latest frame of ``handle_poses``.

``PathPublisher``: one publisher with the path topic's QoS from the graph's registry
(``dragon_ros.graph_names``: RELIABLE + TRANSIENT_LOCAL, depth 1, what kinematics subscribes),
so a kinematics node that starts after the publish still gets the path. ``PoseWatch``: a raw
subscription to ``handle_poses`` (RELIABLE + TRANSIENT_LOCAL, keep last 1: the newest frame,
also one published before the client subscribed), decoded with ``dragon_ros.cdr`` (224 poses
from bytes in microseconds, where rclpy would build 224 Python objects per frame).
"""

import threading
import time

from dragon_ros.cdr import CdrError, decode_pose_array
from dragon_ros.graph_names import topic
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from .errors import DragonTimeout, DragonUnavailable
from .results import array, Poses, stamp_seconds

__all__ = ['PathPublisher', 'PoseWatch', 'qos_of']


def qos_of(name, depth=None):
    """Return the QoS of graph topic ``name`` (its registry entry; ``depth`` to keep fewer)."""
    entry = topic(name)
    return QoSProfile(depth=depth or entry.depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if entry.transient_local
                      else DurabilityPolicy.VOLATILE)


class PathPublisher:
    """Publishes paths on the graph's ``path`` topic (latched: depth 1, transient local)."""

    def __init__(self, host, namespace):
        self.host = host
        self.publisher = host.node.create_publisher(Path, namespace + '/path', qos_of('path'),
                                                    callback_group=host.group)

    def publish(self, path):
        """Publish ``path`` (a nav_msgs/Path); the kinematics node plays it when it gets it."""
        self.publisher.publish(path)

    def subscribers(self):
        """Return how many subscribers the path topic has now (kinematics, a recorder)."""
        return self.publisher.get_subscription_count()

    def destroy(self):
        """Destroy the publisher on the host's node."""
        self.host.node.destroy_publisher(self.publisher)


class PoseWatch:
    """Keeps the newest ``handle_poses`` frame (positions (H, 2) m, stamp s)."""

    def __init__(self, host, namespace):
        self.host = host
        self.frames = 0
        self.bad_frames = 0
        self._latest = None
        self._arrived = threading.Event()
        self.subscription = host.node.create_subscription(
            PoseArray, namespace + '/handle_poses', self._on_frame,
            qos_of('handle_poses', depth=1), callback_group=host.group, raw=True)

    def _on_frame(self, data):
        try:
            sec, nanosec, _, positions, _ = decode_pose_array(data)
        except CdrError:
            self.bad_frames += 1
            return
        self._latest = Poses(array(positions[:, :2]), stamp_seconds(sec, nanosec))
        self.frames += 1
        self._arrived.set()

    def latest(self, timeout_s):
        """Return the newest frame; wait up to ``timeout_s`` for the first (DragonTimeout)."""
        deadline = time.monotonic() + timeout_s
        while self._latest is None:
            if not self.host.ok():
                raise DragonUnavailable('the client is closed', 'handle_poses')
            if time.monotonic() >= deadline:
                raise DragonTimeout('no frame within %.3g s (is kinematics up?)' % timeout_s,
                                    'handle_poses')
            self._arrived.wait(0.05)
        return self._latest

    def destroy(self):
        """Destroy the subscription on the host's node."""
        self.host.node.destroy_subscription(self.subscription)
