"""
``DragonClient``: the Bench Dragon graph for another stack, one method per service.

Each method takes the request's fields as keyword arguments (a field left at 0 or empty: the
graph's dragon's value, as in the ``.srv`` files), waits for the answer and returns a frozen
result (``results``) or raises ``DragonError`` (``errors``); ``timeout_s`` bounds each call
(default: the client's). Names and types come from the graph's registry
(``dragon_ros.graph_names``). docs/client.md documents every method, its units, its result
and the threading model.
"""

import importlib
import time

from dragon_ros.graph_names import ACTIONS, NAMESPACE, SERVICES
from rclpy.action import ActionClient
from rclpy.validate_namespace import validate_namespace

from .calls import SERVICE_QOS, ServiceCaller, wait_ready
from .errors import DragonUnavailable
from .following import PathPublisher, PoseWatch
from .goals import NAME as ACTION_NAME, TurnaroundGoal
from .hosts import CallerNode, OwnNode
from .requests import path_of, request_of
from .results import result_of

__all__ = ['DEFAULT_TIMEOUT_S', 'DragonClient', 'RESEND_S']

#: Default bound (s) of one call: above the planner's own request bound (request_timeout_s,
#: 60 s by default), so a request the planner stops is answered with its reason first.
DEFAULT_TIMEOUT_S = 90.0
#: A brand-new client's request unanswered this long (s) is sent again (``calls``): a lost
#: answer then costs this long (rare: none in 190 first calls here), and a first
#: request the server takes longer than this for is computed twice.
RESEND_S = 10.0


def _interface(full_name):
    """Return the class of 'pkg/srv/Name' or 'pkg/action/Name'."""
    package, kind, name = full_name.split('/')
    return getattr(importlib.import_module('%s.%s' % (package, kind)), name)


class DragonClient:
    """
    The graph under ``namespace`` through a node of its own (or ``node``, the caller's).

    Without ``node`` the client makes a node in an rclpy context of its own (``domain_id``:
    None = ROS_DOMAIN_ID) and spins it in a private thread; with ``node`` its entities go on
    that node and the executor that spins it completes the calls (call from another thread).
    ``timeout_s`` (s): the default bound of each call; ``resend_s`` (s): when a brand-new
    client's unanswered first request is sent again (None: never). Use it as a context
    manager, or call ``close()``.
    """

    def __init__(self, namespace=NAMESPACE, node=None, timeout_s=DEFAULT_TIMEOUT_S,
                 resend_s=RESEND_S, domain_id=None):
        validate_namespace(namespace)
        self.namespace = namespace.rstrip('/') or ''
        self.timeout_s, self.resend_s = float(timeout_s), resend_s
        self._host = OwnNode(domain_id) if node is None else CallerNode(node)
        self._callers, self._servers = {}, {}
        self._action = self._path_publisher = self._poses = None
        self._goals = 0
        try:
            for service in SERVICES:
                name = service.name.rsplit('/', 1)[-1]
                self._callers[name] = ServiceCaller(self._host, name, _interface(
                    service.srvtype), self._path(service.name))
                self._servers[name] = service.server
            action, = (a for a in ACTIONS if a.name.endswith(ACTION_NAME))
            self._action_type = _interface(action.actiontype)
            self._action = ActionClient(
                self._host.node, self._action_type, self._path(action.name),
                callback_group=self._host.group, goal_service_qos_profile=SERVICE_QOS,
                result_service_qos_profile=SERVICE_QOS, cancel_service_qos_profile=SERVICE_QOS)
            self._servers[ACTION_NAME] = action.server
        except BaseException:
            self.close()
            raise

    def _path(self, relative):
        return '%s/%s' % (self.namespace, relative)

    @property
    def node(self):
        """Return the node the client's entities are on (its own, or the caller's)."""
        return self._host.node

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        """Destroy the client's entities (and its own node and context); idempotent."""
        host, self._host = self._host, None
        if host is None:
            return
        if isinstance(host, OwnNode):
            host.close()   # the node goes, and every entity on it
            return
        for entity in list(self._callers.values()) + [self._path_publisher, self._poses]:
            if entity is not None:
                entity.destroy()
        if self._action is not None:
            self._action.destroy()

    def _live_host(self):
        if self._host is None:
            raise DragonUnavailable('the client is closed')
        return self._host

    # --- the graph --------------------------------------------------------------------------

    def wait_for_graph(self, timeout_s=30.0, servers=None):
        """
        Wait until every service and the action of ``servers`` are in the graph.

        ``servers``: node names ('kinematics', 'planner'); None: all. Returns the seconds it
        took; DragonUnavailable naming what is missing after ``timeout_s``.
        """
        started = time.monotonic()
        host = self._live_host()
        wanted = {n for n, s in self._servers.items() if servers is None or s in servers}
        ready = {n: c.is_ready for n, c in self._callers.items() if n in wanted}
        if ACTION_NAME in wanted:
            ready[ACTION_NAME] = self._action.server_is_ready
        missing = list(ready)

        def all_ready():
            missing[:] = [n for n, is_ready in ready.items() if not is_ready()]
            return not missing
        try:
            wait_ready(all_ready, started + timeout_s, host, 'the graph')
        except DragonUnavailable:
            if not host.ok():
                raise
            raise DragonUnavailable('not in the graph after %g s: %s (under %s)' % (
                timeout_s, ', '.join(self._path(n) for n in missing), self.namespace or '/'))
        return time.monotonic() - started

    def stats(self):
        """Return {service: (requests sent, copies resent)} of the calls so far."""
        return {n: (c.sent, c.resends) for n, c in self._callers.items()}

    def _call(self, name, timeout_s, **fields):
        caller = self._callers[name]
        request = request_of(caller.client.srv_type.Request, fields)
        self._live_host()
        response = caller.call(request, self.timeout_s if timeout_s is None else timeout_s,
                               self.resend_s)
        return result_of(name, response)

    # --- the planner ------------------------------------------------------------------------

    def coil_in_limit(self, *, pitch=0.0, head_speed=0.0, timeout_s=None):
        """Return the first contact while coiling in (pitch m, head_speed m/s): a result."""
        return self._call('coil_in_limit', timeout_s, pitch=pitch, head_speed=head_speed)

    def search_pitch(self, *, pitch_min=0.0, pitch_max=0.0, tolerance=0.0,
                     turnaround_radius=0.0, method='', timeout_s=None):
        """Return the minimal pitch in [pitch_min, pitch_max] to tolerance (m): a result."""
        return self._call('search_pitch', timeout_s, pitch_min=pitch_min, pitch_max=pitch_max,
                          tolerance=tolerance, turnaround_radius=turnaround_radius,
                          method=method)

    def plan_turnaround(self, *, pitch=0.0, turnaround_radius=0.0, radius_ratio=0.0,
                        radius_ratios=(), sweep_weights=(), population=0, generations=0, seed=0,
                        timeout_s=None):
        """Return the shortest collision-free turnaround (the GA): PlanTurnaroundResult."""
        return self._call('plan_turnaround', timeout_s, pitch=pitch,
                          turnaround_radius=turnaround_radius, radius_ratio=radius_ratio,
                          radius_ratios=radius_ratios, sweep_weights=sweep_weights,
                          population=population, generations=generations, seed=seed)

    def plan_turnaround_action(self, *, pitch=0.0, turnaround_radius=0.0, radius_ratio=0.0,
                               radius_ratios=(), sweep_weights=(), population=0, generations=0,
                               seed=0, feedback=None, timeout_s=None):
        """Start the GA as a goal (feedback per generation, cancel); return its TurnaroundGoal."""
        fields = {'pitch': pitch, 'turnaround_radius': turnaround_radius,
                  'radius_ratio': radius_ratio, 'radius_ratios': radius_ratios,
                  'sweep_weights': sweep_weights, 'population': population,
                  'generations': generations, 'seed': seed}
        goal = request_of(self._action_type.Goal, fields)
        first, self._goals = self._goals == 0, self._goals + 1
        return TurnaroundGoal(self._live_host(), self._action, goal, feedback,
                              self.timeout_s if timeout_s is None else timeout_s, self.resend_s,
                              first)

    def max_head_speed(self, *, pitch=0.0, turnaround_radius=0.0, speed_limit=0.0, t_start=0.0,
                       t_end=0.0, timeout_s=None):
        """Return the largest head speed (m/s) on the turnaround in [t_start, t_end] (s)."""
        return self._call('max_head_speed', timeout_s, pitch=pitch,
                          turnaround_radius=turnaround_radius, speed_limit=speed_limit,
                          t_start=t_start, t_end=t_end)

    def first_contact(self, *, path=None, pieces=(), head_speed=0.0, timeout_s=None):
        """Return the first touch of two benches along a path ((N, 2) m, a Path) or pieces."""
        return self._call('first_contact', timeout_s, path=path, pieces=pieces,
                          head_speed=head_speed)

    def path_head_speed(self, *, path=None, pieces=(), speed_limit=0.0, timeout_s=None):
        """Return the largest head speed (m/s) along a path keeping every handle <= speed_limit."""
        return self._call('path_head_speed', timeout_s, path=path, pieces=pieces,
                          speed_limit=speed_limit)

    # --- the kinematics ---------------------------------------------------------------------

    def get_state(self, *, scenario='', pitch=0.0, head_speed=0.0, times=(), timeout_s=None):
        """Return full states at up to 20 scenario times (s): GetStateResult of States."""
        return self._call('get_state', timeout_s, scenario=scenario, pitch=pitch,
                          head_speed=head_speed, times=times)

    def get_state_table(self, *, scenario='', pitch=0.0, head_speed=0.0, times=(),
                        timeout_s=None):
        """Return a table at 1 .. 301 scenario times (s): a StateTable of (H, T) arrays."""
        return self._call('get_state_table', timeout_s, scenario=scenario, pitch=pitch,
                          head_speed=head_speed, times=times)

    def set_path(self, *, path=None, pieces=(), head_speed=0.0, timeout_s=None):
        """Make kinematics play a path (or pieces) at head_speed (m/s): SetPathResult."""
        return self._call('set_path', timeout_s, path=path, pieces=pieces,
                          head_speed=head_speed)

    # --- following --------------------------------------------------------------------------

    def publish_path(self, path):
        """
        Publish a path ((N, 2) m or nav_msgs/Path) on ``<ns>/path``; return the message.

        Latched (RELIABLE + TRANSIENT_LOCAL, depth 1): a kinematics node that starts later
        gets it too. No answer: ``set_path`` says whether it was accepted.
        """
        host = self._live_host()
        if self._path_publisher is None:
            self._path_publisher = PathPublisher(host, self.namespace)
        message = path_of(path)
        self._path_publisher.publish(message)
        return message

    def latest_poses(self, timeout_s=None):
        """
        Return the newest ``handle_poses`` frame: Poses(positions (H, 2) m, stamp_s).

        Subscribes on first use; waits up to ``timeout_s`` for a first frame (DragonTimeout).
        """
        host = self._live_host()
        if self._poses is None:
            self._poses = PoseWatch(host, self.namespace)
        return self._poses.latest(self.timeout_s if timeout_s is None else timeout_s)
