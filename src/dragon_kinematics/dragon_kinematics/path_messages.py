"""
The kinematics node's path input: the ``path`` topic and the ``~/set_path`` service (node side).

Both take a path of a client's own (``route_request``: the poses of a ``nav_msgs/Path`` or
``dragon_msgs/PathPiece[]``), prove that the graph's chain can follow it and hand the node a
``RouteScenario`` to play from its first point (``play``). A path that cannot be played is
refused with the reason: the service answers ``success: false``, a message on the topic is
logged (throttled) and shown on /diagnostics as '<node>: path'; the node keeps playing what it
played before. ``path`` is RELIABLE + TRANSIENT_LOCAL, depth 1 (a path published before the
node started still arrives; ``graph_names``), overridable (``qos_overrides``). It is taken as
bytes and its positions read from them (``dragon_ros.cdr.decode_path_points``): rclpy's own
deserialisation of a 100,000-pose path held the GIL for 1.6 s, and the node's frames with it;
bytes that are not little-endian CDR go to rclpy's.
"""

import threading

from dragon_msgs.srv import SetPath
from dragon_ros import qos_overrides
from dragon_ros.cdr import CdrError, decode_path_points
from dragon_ros.diagnostics import OK, WARN
from nav_msgs.msg import Path
from rclpy.serialization import deserialize_message

from .request_budget import state_budget
from .route_request import followed_route
from .scenarios import route_scenario

__all__ = ['PathInput', 'PATH_QOS']

PATH_QOS = qos_overrides.publisher_profile('path')


class PathInput:
    """
    The ``path`` subscription and ``~/set_path`` service of ``node``.

    ``play(scenario)`` is called with each accepted path's RouteScenario and raises ValueError
    when the node cannot switch to it; ``dragon`` is the graph's Dragon. Callbacks run in
    ``callback_group``.
    """

    def __init__(self, node, dragon, play, callback_group):
        self._node, self._dragon, self._play = node, dragon, play
        self._lock = threading.Lock()
        self._last = (OK, 'no path received yet')
        self.subscription = qos_overrides.subscription(
            node, Path, 'path', self._on_path, PATH_QOS, callback_group=callback_group, raw=True)
        self.service = node.create_service(SetPath, '~/set_path', self._on_set_path,
                                           callback_group=callback_group)

    def _accept(self, path, pieces, head_speed, name):
        """Play the path; return (length m, duration s); ValueError with the reason if not."""
        route, speed = followed_route(path, pieces, head_speed, self._dragon, state_budget(),
                                      name)
        scenario = route_scenario(route, speed, self._dragon.geometry)
        self._play(scenario)
        with self._lock:
            self._last = (OK, 'playing a path of %.6g m (%d pieces) at %.6g m/s, %.6g s'
                          % (route.length, route.pieces, speed, scenario.t_default[1]))
        return route.length, scenario.t_default[1]

    def _refused(self, source, reason):
        with self._lock:
            self._last = (WARN, 'refused the last path (%s): %s' % (source, reason))

    def _on_path(self, data):
        try:
            length, duration = self._accept(_path_points(data), [], 0.0, 'path')
        except ValueError as error:  # includes ChainError, OverBudget
            self._refused('topic path', error)
            self._node.get_logger().error(
                'refused a path on %s: %s; still playing what played before'
                % (self.subscription.topic_name, error), throttle_duration_sec=1.0)
            return
        self._node.get_logger().info('playing the path received on %s: %.6g m, %.6g s'
                                     % (self.subscription.topic_name, length, duration))

    def _on_set_path(self, request, response):
        try:
            response.length, response.duration = self._accept(
                request.path, request.pieces, request.head_speed, 'set_path')
            response.success, response.message = True, ''
        except ValueError as error:
            self._refused('~/set_path', error)
            response.success, response.message = False, str(error)
            response.length = response.duration = 0.0
        return response

    def status(self):
        """Return (level, message, {}) of the last path: what plays, or why it was refused."""
        with self._lock:
            return self._last + ({},)


def _path_points(data):
    """Return the (N, 2) positions of serialized nav_msgs/Path bytes; ValueError if unreadable."""
    try:
        return decode_path_points(data)
    except CdrError as error:
        try:   # big-endian or another encapsulation: rclpy reads what it can
            return deserialize_message(data, Path)
        except Exception:  # noqa: B902 - rclpy raises several types for bad bytes
            raise ValueError('not a readable nav_msgs/Path: %s' % error) from None
