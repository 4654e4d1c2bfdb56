"""
The kinematics node's path input: the ``path`` topic and the ``~/set_path`` service (node side).

Both take a path of a client's own (``route_request``: the poses of a ``nav_msgs/Path`` or
``dragon_msgs/PathPiece[]``) in the node's frame (``frame_id``; a header without a frame, or in
one of ``same_frames``, is taken as that frame, any other frame is refused), prove within
``path_budget_s`` that the graph's chain can follow it (``route_request.followed_route``:
estimated first, stopped at the bound) and hand the node a route scenario to play from its
first point (``play``). A path that cannot be played is refused with the reason: the service
answers ``success: false``, a message on the topic is logged (throttled) and shown on
/diagnostics as '<node>: path', naming the topic's publishers; the node keeps playing what it
played before. Each path played is published on ``~/route`` (nav_msgs/Path: its joints,
curves every degree, at most 100,001 points or 8 MB; stamped when its playback started;
transient local, 10 deep), so a recorder's bag holds every route played, from the topic or
the service.

The work never runs where the stream or the state services run: ``~/set_path`` has a callback
group of its own, and the topic's callback only leaves the newest bytes for a worker thread,
so paths that arrive faster than they are checked are coalesced to the newest (the others
counted as superseded). A topic path refused, or stopped at its bound, is remembered by its
bytes, frame and bound in ``$ROS_HOME/dragon/refused_paths.json`` (``RefusedPaths``): the
latched copy a restarted node receives again is ignored at once, with the reason it had.

``path`` is read RELIABLE + TRANSIENT_LOCAL, depth 1 (a path published before the node started
still arrives; ``graph_names``), overridable (``qos_overrides``), and by a second, VOLATILE
reader that meets the publishers a TRANSIENT_LOCAL reader cannot (rclpy's and nav2's default).
It is taken as bytes and its positions read from them (``dragon_ros.cdr.decode_path_points``):
rclpy's own deserialisation of a 100,000-pose path held the GIL for 1.6 s, and the node's frames
with it; bytes that are not little-endian CDR go to rclpy's.
"""

from copy import copy
import hashlib
import json
import math
import os
import pathlib
import threading
import time

from dragon_msgs.srv import SetPath
from dragon_ros import qos_overrides
from dragon_ros.cdr import CdrError, decode_path_points, encode_path, header_frame_id
from dragon_ros.diagnostics import OK, WARN
from dragon_ros.publishing import publish
from nav_msgs.msg import Path
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.qos import DurabilityPolicy
from rclpy.serialization import deserialize_message

from .arguments import shown
from .interrupt import Interrupted, stop_when, StopToken
from .request_budget import Budget, state_budget
from .route_request import followed_route
from .scenarios import route_scenario

__all__ = ['PathInput', 'PATH_QOS', 'RefusedPaths']

PATH_QOS = qos_overrides.publisher_profile('path')
ROUTE_QOS = qos_overrides.publisher_profile('kinematics/route')
_VOLATILE_PATH_QOS = copy(PATH_QOS)
_VOLATILE_PATH_QOS.durability = DurabilityPolicy.VOLATILE
#: Bytes equal to the last ones within this time (s) are the same message through both readers.
_SAME_PATH_S = 1.0
#: After a topic path's check, the worker rests this many times as long as it took (at most
#: ``_REST_MAX_S``), so that paths sent back to back take at most half the node's interpreter.
_REST_PER_CHECK, _REST_MAX_S = 1.0, 1.0
_FROM_TOPIC = None   # a refusal's source: the topic, its publishers named by ``status``


class PathInput:
    """
    The ``path`` subscription and ``~/set_path`` service of ``node``.

    ``play(scenario)`` is called with each accepted path's route scenario and raises ValueError
    when the node cannot switch to it; ``dragon`` is the graph's Dragon; ``limits()`` returns
    (frame_id, budget s, frames declared the same) as the node's parameters say now.
    """

    def __init__(self, node, dragon, play, limits):
        self._node, self._dragon, self._play, self._limits = node, dragon, play, limits
        self._lock = threading.Condition()
        self._last = (OK, '', 'no path received yet')
        self._newest, self._superseded, self._closing = None, 0, StopToken()
        self._refused = RefusedPaths(_refused_paths_file())
        group = MutuallyExclusiveCallbackGroup()
        self.subscription = qos_overrides.subscription(
            node, Path, 'path', self._on_path, PATH_QOS, callback_group=group, raw=True,
            tolerated=('DURABILITY',))
        # DDS matches no VOLATILE publisher (rclpy's and nav2's default) to a TRANSIENT_LOCAL
        # reader: a second, volatile reader meets those; a latched publisher reaches both,
        # and its second copy is dropped (``_on_path``).
        self._volatile = node.create_subscription(
            Path, 'path', self._on_path, _VOLATILE_PATH_QOS, callback_group=group, raw=True)
        self._last_bytes, self._last_at = None, -math.inf
        self._route_pub = qos_overrides.publisher(node, Path, '~/route', ROUTE_QOS)
        self.service = node.create_service(SetPath, '~/set_path', self._on_set_path,
                                           callback_group=MutuallyExclusiveCallbackGroup(),
                                           qos_profile=qos_overrides.service_profile())
        self._worker = threading.Thread(target=self._work, name='path_check', daemon=True)
        self._worker.start()

    def close(self):
        """Stop the worker: a check in progress ends at its next checkpoint."""
        self._closing.request('the node is stopping')
        with self._lock:
            self._lock.notify_all()
        self._worker.join(timeout=5.0)

    def _accept(self, path, pieces, head_speed, name, frame):
        """Play the path; return (length m, duration s); ValueError with the reason if not."""
        frame_id, seconds, same = self._limits()
        if frame and frame != frame_id and frame not in same:
            raise ValueError('%s: the path is in frame %s, the dragon moves in %s (the kinematics '
                             "node's frame_id) and no transform is known: send it in '%s', or "
                             'declare the two the same: -p same_frames:="[\'%s\']"'
                             % (name, shown(frame), shown(frame_id), frame_id, frame))
        route, speed = followed_route(path, pieces, head_speed, self._dragon,
                                      _budget(seconds), name)
        scenario = route_scenario(route, speed, self._dragon.geometry)
        self._play(scenario)
        now = self._node.get_clock().now().seconds_nanoseconds()
        publish(self._node, self._route_pub, encode_path(*now, frame_id, route.polyline()))
        with self._lock:
            self._last = (OK, '', 'playing a path of %.6g m (%d pieces) at %.6g m/s, %.6g s'
                          % (route.length, route.pieces, speed, scenario.t_default[1]))
        return route.length, scenario.t_default[1]

    def _refuse(self, source, reason):
        with self._lock:
            self._last = (WARN, source, reason)

    def _on_path(self, data):
        """Leave the newest bytes for the worker (a path not yet taken is superseded)."""
        data, now = bytes(data), time.monotonic()
        with self._lock:
            if data == self._last_bytes and now - self._last_at < _SAME_PATH_S:
                return      # the same message through the other reader
            self._last_bytes, self._last_at = data, now
            if self._newest is not None:
                self._superseded += 1
            self._newest = data
            self._lock.notify_all()

    def _work(self):
        while True:
            with self._lock:
                while self._newest is None and not self._closing():
                    self._lock.wait()
                if self._closing():
                    return
                data, self._newest = self._newest, None
            started = time.monotonic()
            try:
                with stop_when(self._closing):
                    self._check_topic_path(data)
            except Interrupted:
                return
            # The stream first: checks back to back would hold the interpreter (the GIL) from
            # the frame timer on a slow machine; resting as long as the check took leaves it
            # at least half, whatever the machine's speed (newer paths wait, coalesced).
            self._closing.wait(min(_REST_MAX_S, (time.monotonic() - started) * _REST_PER_CHECK))

    def _check_topic_path(self, data):
        topic = self.subscription.topic_name
        key = self._refused.key(data, self._limits())
        reason = self._refused.get(key)
        if reason is not None:
            self._refuse(_FROM_TOPIC, reason + ' (refused before: not checked again)')
            self._node.get_logger().warning('ignored a path on %s already refused: %s'
                                            % (topic, reason), throttle_duration_sec=5.0)
            return
        try:
            frame, points = _path_frame_and_points(data)
            length, duration = self._accept(points, [], 0.0, 'path', frame)
        except ValueError as error:  # includes ChainError, OverBudget
            self._refused.add(key, str(error))
            self._refuse(_FROM_TOPIC, error)
            self._node.get_logger().error(
                'refused a path on %s: %s; still playing what played before' % (topic, error),
                throttle_duration_sec=1.0)
            return
        self._node.get_logger().info('playing the path received on %s: %.6g m, %.6g s'
                                     % (topic, length, duration))

    def _publishers(self):
        """Name the nodes that publish on ``path`` (whose path is refused or ignored)."""
        try:
            infos = self._node.get_publishers_info_by_topic(self.subscription.topic_name)
        except Exception:  # noqa: B902 - a graph query during shutdown: name nobody
            infos = []
        names = sorted({'%s/%s' % (i.node_namespace.rstrip('/'), i.node_name) for i in infos})
        return ', '.join(names) or 'a publisher gone since'

    def _on_set_path(self, request, response):
        try:
            with stop_when(self._closing):
                response.length, response.duration = self._accept(
                    request.path, request.pieces, request.head_speed, 'set_path',
                    request.path.header.frame_id)
            response.success, response.message = True, ''
        except (ValueError, Interrupted) as error:
            self._refuse('~/set_path', error)
            response.success, response.message = False, str(error)
            response.length = response.duration = 0.0
        return response

    def status(self):
        """Return (level, message, values) of the last path: what plays, or why it was refused."""
        with self._lock:
            level, source, message = self._last
            values = {'superseded paths': str(self._superseded)}
        if level == OK:
            return level, message, values
        # Named now, not at the refusal: a restarted node hears a latched path before it has
        # discovered who published it.
        source = source or 'topic path from %s' % self._publishers()
        return level, 'refused the last path (%s): %s' % (source, message), values


class RefusedPaths:
    """
    Topic paths refused before, by content: {sha256 of bytes, frame and bound: the reason}.

    Kept in a JSON file (``path``; None keeps them in memory only), the newest ``keep``.
    """

    def __init__(self, path, keep=64):
        self._path, self._keep = path, keep
        self._reasons = {}
        if path is not None:
            try:
                self._reasons = dict(json.loads(path.read_text()))
            except (OSError, ValueError, TypeError):
                self._reasons = {}   # none yet, or unreadable: start afresh

    @staticmethod
    def key(data, limits):
        """Return the key of path bytes ``data`` taken with ``limits`` (``PathInput``'s)."""
        digest = hashlib.sha256(bytes(data))
        digest.update(repr(limits).encode())
        return digest.hexdigest()

    def get(self, key):
        """Return the reason the path of ``key`` was refused, or None."""
        return self._reasons.get(key)

    def add(self, key, reason):
        """Remember a refusal; write the file (a failure to write only loses the memory)."""
        self._reasons.pop(key, None)
        self._reasons[key] = reason
        while len(self._reasons) > self._keep:
            self._reasons.pop(next(iter(self._reasons)))
        if self._path is None:
            return
        try:
            self._path.parent.mkdir(parents=True, exist_ok=True)
            scratch = self._path.with_suffix('.tmp%d' % os.getpid())
            scratch.write_text(json.dumps(list(self._reasons.items())))
            os.replace(scratch, self._path)
        except OSError:
            pass


def _refused_paths_file():
    home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return pathlib.Path(home) / 'dragon' / 'refused_paths.json'


def _budget(seconds):
    """Return the path check's budget: ``seconds`` at the state services' throughput."""
    state = state_budget()
    return Budget(seconds, state.memory, state.placements_per_s,
                  'path_budget_s %g' % seconds, state.memory_source)


def _path_frame_and_points(data):
    """Return (header frame, (N, 2) positions) of serialized nav_msgs/Path bytes; ValueError."""
    try:
        return header_frame_id(data), decode_path_points(data)
    except CdrError as error:
        try:   # big-endian or another encapsulation: rclpy reads what it can
            path = deserialize_message(data, Path)
        except Exception:  # noqa: B902 - rclpy raises several types for bad bytes
            raise ValueError('not a readable nav_msgs/Path: %s' % error) from None
        return path.header.frame_id, path
