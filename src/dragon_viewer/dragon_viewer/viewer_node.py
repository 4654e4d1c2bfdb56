"""
The viewer node (``viewer``): the running graph, live, in Foxglove and in a page of our own.

Subscribes raw (CDR bytes, never deserialized here) to handle_poses, dragon_state, contacts,
kinematics/markers and planner/plan, relays every message to the Foxglove WebSocket server
(``foxglove_relay``, ws://HOST:foxglove_port) plus a red-box layer over the touching benches
(``viewer/contact_markers``), and keeps the newest state and contacts for the page server
(``page_server``, http://HOST:page_port/). Both bind loopback unless ``host`` says otherwise;
port 0 picks a free port (its /diagnostics status 'viewer: servers' says which, with the
values page_url and foxglove_url; the log line too, for a person).

Parameters: host ('127.0.0.1'), foxglove_port (8765), page_port (8766), page_rate_hz (20).
"""

import os
import time

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time
from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import DRAGON
from dragon_ros.cdr import CdrError, decode_pose_array
from dragon_ros.diagnostics import HARDWARE_ID, servers_status, SERVERS_TASK, Updater
from dragon_ros.errors import ConfigError
from dragon_ros.node_runner import run
from dragon_ros.parameters import declare, declare_dragon, warn_unknown_overrides
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from .contact_markers import contact_marker_array
from .foxglove_relay import FoxgloveRelay
from .page_server import PageServer
from .ports import DEFAULT_PORTS
from .scene import CONTACTS_TYPE, Scene, STATE_TYPE
from .topics import CONTACT_MARKERS, make_typestore, RELAYED, ros2msg_schema

MARKER_PERIOD_S = 0.1
GRAPH_CHECK_PERIOD_S = 0.5
# Best effort, newest only: a viewer that lags must never hold a publisher back. The plan is
# published once (transient local): ask for it so a late viewer still gets it.
LIVE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


class ViewerNode(Node):
    """Raw subscriptions feeding a FoxgloveRelay and the page's Scene."""

    def __init__(self, **kwargs):
        super().__init__('viewer', **kwargs)
        host = declare(self, 'host', '127.0.0.1', 'Address both servers bind (loopback default)',
                       read_only=True)
        fox_port = declare(self, 'foxglove_port', DEFAULT_PORTS[0],
                           'Foxglove WebSocket port (0 = any)', 0, 65535, read_only=True)
        page_port = declare(self, 'page_port', DEFAULT_PORTS[1], 'Port of the page (0 = any)', 0,
                            65535, read_only=True)
        rate = declare(self, 'page_rate_hz', 20.0, 'Most frames a second pushed to each page',
                       0.5, 100.0, read_only=True)
        self._geometry = declare_dragon(self, DRAGON, Dragon).geometry
        warn_unknown_overrides(self)
        share = get_package_share_directory('dragon_msgs')
        typestore = make_typestore([('dragon_msgs', os.path.join(share, 'msg'))])
        topics = {self.resolve_topic_name(t.name): t for t in RELAYED + (CONTACT_MARKERS,)}
        self._markers_topic = self.resolve_topic_name(CONTACT_MARKERS.name)
        try:
            self.relay = FoxgloveRelay({name: (t.msgtype, ros2msg_schema(typestore, t.msgtype))
                                        for name, t in topics.items()}, host, fox_port)
        except RuntimeError as error:   # the port is taken or the host is not ours
            raise ConfigError(str(error)) from None
        self.scene = Scene(typestore, self._geometry.width, self._geometry.hole_offset)
        page = os.path.join(get_package_share_directory('dragon_viewer'), 'web', 'index.html')
        with open(page, 'rb') as stream:
            self.page = PageServer(stream.read(), self.scene.snapshot, host, page_port, rate)
        try:
            self.page.start()
        except RuntimeError as error:
            self.relay.close()
            raise ConfigError(str(error)) from None
        self._lengths = self._geometry.bench_lengths()
        self._poses, self._last_markers = None, 0.0
        self._subs = [self._subscribe(name, topic) for name, topic in topics.items()
                      if topic is not CONTACT_MARKERS]
        self._poses_topic = self.resolve_topic_name('handle_poses')
        self.create_timer(GRAPH_CHECK_PERIOD_S, self._check_graph)
        # Where to watch, in a form a program reads (the start script and the main job print
        # it from here: diagnostics.viewer_addresses).
        Updater(self, HARDWARE_ID).add(
            SERVERS_TASK, lambda: servers_status(self.page.url, self.relay.url))
        self.get_logger().info(
            'Foxglove: open the app, "Open connection", Foxglove WebSocket %s (layout: '
            'share/dragon_viewer/layouts/dragon.json); page: %s' % (self.relay.url, self.page.url))

    def _subscribe(self, name, topic):
        module, cls = topic.python_type
        msg_class = getattr(__import__(module, fromlist=[cls]), cls)
        qos = PLAN_QOS if topic.transient_local else LIVE_QOS
        return self.create_subscription(msg_class, topic.name, self._callback(name, topic),
                                        qos, raw=True)

    def _callback(self, name, topic):
        def on_message(data):
            self.relay.relay(name, data, time.time_ns())
            if topic.msgtype in (STATE_TYPE, CONTACTS_TYPE):
                self.scene.put(topic.msgtype, data)
            if topic.name == 'handle_poses':
                self._poses = data
            elif topic.msgtype == CONTACTS_TYPE:
                self._relay_contact_markers(data)
        return on_message

    def _relay_contact_markers(self, contacts):
        now = time.monotonic()
        if (self._poses is None or now - self._last_markers < MARKER_PERIOD_S
                or not self.relay.wants(self._markers_topic)):
            return
        self._last_markers = now
        try:
            sec, nanosec, frame_id, positions, _ = decode_pose_array(self._poses)
            pairs = self.scene.pairs(contacts)
        except (CdrError, ValueError) as error:
            self.get_logger().warning('no contact markers: %s' % error,
                                      throttle_duration_sec=5.0)
            return
        stamp = Time(sec=sec, nanosec=nanosec)
        self.relay.relay(self._markers_topic, contact_marker_array(
            positions, pairs, self._lengths, self._geometry.width, frame_id, stamp))

    def _check_graph(self):
        self.scene.set_graph_up(self.count_publishers(self._poses_topic) > 0)

    def destroy_node(self):
        """Stop both servers, then destroy the node."""
        self.page.stop()
        self.relay.close()
        super().destroy_node()


def main(args=None):
    """Run the viewer until SIGINT / SIGTERM; exit code 0, or 2 when a server cannot start."""
    return run(ViewerNode, 'viewer', args)
