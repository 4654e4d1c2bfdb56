"""
The main job's own node, ``/dragon/main_job``: watches the playback, starts it, calls the planner.

It also hears /diagnostics, where the viewer says where to watch it
(``dragon_ros.diagnostics.viewer_addresses``): ``on_viewer(page URL, Foxglove URL)`` is called
once, from the spinning thread, when the job's viewer is first heard.

``ClientSession`` runs a ``JobClient`` in a context of its own, spun by a background thread, so
the job's main thread can wait on the graph (and compute the report) meanwhile; the job's waits
poll with ``wait_until`` instead of spinning. The context is initialised without rclpy's signal
handlers: SIGINT stays a KeyboardInterrupt in the main thread, which brings the graph down,
where rclpy's handler would only shut this context down and leave the job waiting.
"""

import math
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from dragon_msgs.msg import DragonState
from dragon_ros.cdr import CdrError, decode_state_time
from dragon_ros.diagnostics import DIAGNOSTICS_QOS, viewer_addresses
from dragon_ros.qos_overrides import publisher_profile
from nav_msgs.msg import Path
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from .processes import NAMESPACE

START_TIMEOUT_S = 30.0
RESEND_S = 2.0
# The job counts states and reads their scenario time only: volatile, a few in flight.
STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# A path as a robot stack publishes it: the graph's QoS of 'path' (latched for late joiners).
PATH_QOS = publisher_profile('path')


class JobError(RuntimeError):
    """A step of the main job could not be done (the graph did not come up...)."""


def wait_until(predicate, timeout, period=0.1):
    """Poll ``predicate()`` every ``period`` s for up to ``timeout`` s; return its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return predicate()


class JobClient(Node):
    """Counts the kinematics node's states, sets its time scale, calls the planner's services."""

    def __init__(self, on_viewer=None, **kwargs):
        super().__init__('main_job', namespace=NAMESPACE, **kwargs)
        self.last_scenario_time = -math.inf
        self.states_seen = 0
        self.last_frame_at = None
        self.viewer = None   # (page URL, Foxglove URL) once the viewer said them
        self._on_viewer = on_viewer
        self.create_subscription(DragonState, 'dragon_state', self._on_state, STATE_QOS,
                                 raw=True)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                 DIAGNOSTICS_QOS)
        self._path_pub = self.create_publisher(Path, 'path', PATH_QOS)
        self.path_status = None   # the kinematics node's last 'path' diagnostic message

    def publish_path(self, path):
        """Publish ``path`` (nav_msgs/Path) on ``path``; the scenario time counts anew."""
        self.path_status = None
        self.last_scenario_time = -math.inf
        self._path_pub.publish(path)

    def _on_state(self, data):
        try:
            self.last_scenario_time = decode_state_time(data)[2]
        except CdrError:
            return
        self.states_seen += 1
        self.last_frame_at = time.monotonic()

    def _on_diagnostics(self, array):
        for status in array.status:
            if status.name == 'kinematics: path' and status.message != 'no path received yet':
                self.path_status = status.message
        if self.viewer is not None:
            return
        ours = NAMESPACE + '/viewer'
        for values in viewer_addresses(array):
            if values.get('node') == ours:
                self.viewer = (values['page_url'], values['foxglove_url'])
                if self._on_viewer is not None:
                    self._on_viewer(*self.viewer)
                return

    def start_playback(self, time_scale):
        """Set kinematics' time_scale (the playback goes on from t = 0); JobError if refused."""
        client = self.create_client(SetParameters, 'kinematics/set_parameters')
        if not client.wait_for_service(timeout_sec=START_TIMEOUT_S):
            raise JobError('kinematics/set_parameters never appeared')
        request = SetParameters.Request(
            parameters=[Parameter('time_scale', value=float(time_scale)).to_parameter_msg()])
        # Sent again every RESEND_S until answered (the set is idempotent): a server that has
        # not yet matched this new client's response reader drops its answer (rmw_fastrtps
        # waits 100 ms for that match: "client will not receive response").
        futures = []
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            futures.append(client.call_async(request))
            if wait_until(lambda: any(f.done() for f in futures),
                          min(RESEND_S, deadline - time.monotonic()), period=0.02):
                break
        done = [f for f in futures if f.done() and f.result() is not None]
        for future in futures:
            if not future.done():
                client.remove_pending_request(future)
        if not done:
            raise JobError('kinematics did not answer set_parameters')
        result = done[0].result().results[0]
        if not result.successful:
            raise JobError('kinematics refused time_scale %g: %s' % (time_scale, result.reason))
        self.last_scenario_time = -math.inf

    def node_names(self):
        """Return the names of the nodes seen under NAMESPACE."""
        return {name for name, ns in self.get_node_names_and_namespaces() if ns == NAMESPACE}

    def subscribers(self, topic):
        """Return how many subscribers the graph topic ``topic`` (relative to NAMESPACE) has."""
        return self.count_subscribers(NAMESPACE + '/' + topic)

    def call_all(self, requests):
        """Send every (name, type, request) asynchronously; return name -> (future, sent at)."""
        calls = {}
        for name, srv_type, request in requests:
            client = self.create_client(srv_type, 'planner/' + name)
            if not client.wait_for_service(timeout_sec=START_TIMEOUT_S):
                calls[name] = (None, time.monotonic())
                continue
            sent = time.monotonic()
            future = client.call_async(request)
            future.add_done_callback(
                lambda f, sent=sent: setattr(f, 'seconds', time.monotonic() - sent))
            calls[name] = (future, sent)
        return calls


class ClientSession:
    """A JobClient (``node``) in its own context, spun by a background thread until close()."""

    def __init__(self, on_viewer=None):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = JobClient(on_viewer=on_viewer, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: B902 - shutdown of the context ends the spin
            pass

    def close(self):
        """Stop spinning, destroy the node, shut the context down."""
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=2.0)
