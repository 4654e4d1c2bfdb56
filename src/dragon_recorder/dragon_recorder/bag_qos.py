"""
QoS between the graph and the bag: the recorder's subscriptions, and its publishers' offers.

The recorder subscribes RELIABLE and KEEP_ALL (no queue of ours drops a message) with the
durability of the topic's publisher (``subscription_qos``); a bag's channel carries the QoS its
publishers offered (``offered_qos``, as ``ros2 bag record`` writes it), converted from rclpy's
endpoint info to rosbags' ``Qos`` (``make_qos``; durations as rosbag2 writes them).
"""

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime

__all__ = ['INFINITE_NS', 'duration_time', 'make_qos', 'offered_qos', 'subscription_qos']

# rmw's "infinite" duration, as rosbag2 writes it into metadata.yaml (sec, nsec).
INFINITE_NS = 9223372036854775807


def duration_time(nanoseconds):
    """Convert a QoS duration (int ns, rmw's infinite = 2**63 - 1) to rosbag2's (sec, nsec)."""
    nanoseconds = int(nanoseconds)
    if nanoseconds < 0:
        raise ValueError('a QoS duration must be >= 0 ns, got %d' % nanoseconds)
    return QosTime(sec=nanoseconds // 1_000_000_000, nsec=nanoseconds % 1_000_000_000)


def make_qos(history, depth, reliability, durability, deadline_ns=INFINITE_NS,
             lifespan_ns=INFINITE_NS, liveliness=1, lease_ns=INFINITE_NS, avoid_ros_ns=False):
    """
    Build a rosbags ``Qos`` from rmw's integer enums and durations in ns.

    The integers are rmw's (and rclpy's ``.value``): history 0 system default, 1 keep last,
    2 keep all, 3 unknown; reliability 1 reliable, 2 best effort; durability 1 transient local,
    2 volatile; liveliness 1 automatic. ``depth`` >= 0.
    """
    if int(depth) < 0:
        raise ValueError('QoS depth must be >= 0, got %r' % depth)
    return Qos(history=QosHistory(int(history)), depth=int(depth),
               reliability=QosReliability(int(reliability)),
               durability=QosDurability(int(durability)), deadline=duration_time(deadline_ns),
               lifespan=duration_time(lifespan_ns), liveliness=QosLiveliness(int(liveliness)),
               liveliness_lease_duration=duration_time(lease_ns),
               avoid_ros_namespace_conventions=bool(avoid_ros_ns))


def subscription_qos(spec):
    """RELIABLE, KEEP_ALL (never drop), durability of the publisher (a ``TopicSpec``)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    durability = (DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local
                  else DurabilityPolicy.VOLATILE)
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=durability)


def offered_qos(endpoint_infos):
    """Convert the publishers' QoS in ``endpoint_infos`` (TopicEndpointInfo) to rosbags Qos."""
    profiles = []
    for info in endpoint_infos:
        q = info.qos_profile
        profiles.append(make_qos(
            q.history.value, q.depth, q.reliability.value, q.durability.value,
            q.deadline.nanoseconds, q.lifespan.nanoseconds, q.liveliness.value,
            q.liveliness_lease_duration.nanoseconds, q.avoid_ros_namespace_conventions))
    return profiles
