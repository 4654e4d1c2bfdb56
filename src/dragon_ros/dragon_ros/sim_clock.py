"""
The clock a playback runs on, and /clock for the rest of the graph (kinematics node).

Without ``publish_clock`` the playback follows the node clock: the system clock, or /clock from
someone else (a bag played back with its clock) under ``use_sim_time``. With ``publish_clock``
the node IS the graph's clock: it plays on a steady clock of its own and publishes each tick's
played scenario seconds on ``/clock`` (rosgraph_msgs/Clock; ``dragon_kinematics.playback``: it
starts at 0, runs at ``time_scale``, stands still while paused and never goes back), and stamps
its messages with that same time, so every node with ``use_sim_time`` sees the frames' stamps
as "now". Such a node must not itself follow /clock, or its clock would wait for itself:
``use_sim_time`` is refused on it (at start: with an error, and it stays false).
"""

from builtin_interfaces.msg import Time
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg

from .publishing import publish

__all__ = ['CLOCK_QOS', 'PlaybackClock']

# Latest value only; reliable so that recorders (reliable readers) can take it too, and it still
# reaches rclpy's best-effort /clock readers.
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


class PlaybackClock:
    """``now_s()`` for the playback, ``tick(played_s)`` each frame, ``stamp(played_s)``."""

    def __init__(self, node, publish_clock):
        self._node = node
        self._publisher = None
        self.clock = node.get_clock()
        if not publish_clock:
            return
        if node.get_parameter('use_sim_time').value:
            node.get_logger().error('refused use_sim_time:=true: this node publishes /clock '
                                    '(publish_clock) and cannot follow it; using its own clock')
            node.set_parameters([Parameter('use_sim_time', value=False)])
        node.add_on_set_parameters_callback(self._refuse_sim_time)
        self.clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._publisher = node.create_publisher(ClockMsg, '/clock', CLOCK_QOS)

    @property
    def publishing(self):
        """Whether this node publishes /clock."""
        return self._publisher is not None

    @staticmethod
    def _refuse_sim_time(parameters):
        for parameter in parameters:
            if parameter.name == 'use_sim_time' and parameter.value:
                return SetParametersResult(successful=False, reason=(
                    'this node publishes /clock (publish_clock) and cannot follow it'))
        return SetParametersResult(successful=True)

    def now_s(self):
        """Seconds of the playback's clock now."""
        return self.clock.now().nanoseconds * 1e-9

    def stamp(self, played_s):
        """Header stamp of a frame: the /clock value when publishing it, else the node clock."""
        if self._publisher is None:
            return self._node.get_clock().now().to_msg()
        return _time(played_s)

    def tick(self, played_s):
        """Publish /clock = ``played_s`` (when publishing)."""
        if self._publisher is not None:
            publish(self._node, self._publisher, ClockMsg(clock=_time(played_s)))


def _time(seconds):
    nanoseconds = int(round(max(seconds, 0.0) * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)
