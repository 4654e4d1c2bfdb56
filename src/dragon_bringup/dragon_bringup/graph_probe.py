"""
The start script's view of the ROS graph: which of its nodes are up, and who else is there.

``RosProbe`` is a hidden node of the start script's own process (see its docstring);
``reporting`` tells when "graph up" may be said (every node heard, none listed twice, and not
before ``DISCOVERY_SETTLE_S``: a graph already running is heard and refused first).
"""

import os
import socket
import threading
import time

from .processes import keep_discovery_local, NAMESPACE

__all__ = ['DISCOVERY_SETTLE_S', 'RosProbe', 'reporting']

#: How long (s) the probe listens before it may say "graph up": a DDS participant that misses
#: another's first announcements finds it at the next periodic one (Fast DDS: every 3 s; seen
#: here: a fresh participant listed a running graph's nodes after 0.03-3.08 s, idle or loaded).
DISCOVERY_SETTLE_S = 4.0


class RosProbe:
    """
    Tell whether a node is in the ROS graph, and who else runs under the namespace.

    A hidden node of this process (its name carries this pid) lists the graph's nodes and hears
    /diagnostics, where every node of the graph says who it is (``dragon_ros.namesakes``): a
    node under the namespace from another process than ours is a stranger (another graph); the
    viewer says there where to watch it (``dragon_ros.diagnostics.viewer_addresses``).
    A node killed with SIGKILL stays in the graph until DDS notices (its participant's lease), so
    right after such a restart "up" may mean the old entry, and a restart before "graph up" is
    announced holds the announcement until the old entry is gone (a name listed twice is taken
    for another graph's node until then); it is exact for normal starts.
    """

    def __init__(self, namespace=NAMESPACE):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        from dragon_ros.diagnostics import DIAGNOSTICS_QOS
        from diagnostic_msgs.msg import DiagnosticArray
        keep_discovery_local()  # this process joins the graph on the children's terms
        self._rclpy = rclpy
        self._namespace = namespace
        self._context = rclpy.Context()
        rclpy.init(args=[], context=self._context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.created = time.monotonic()   # discovery counts from here (DISCOVERY_SETTLE_S)
        self._node = rclpy.create_node('_dragon_bringup_%d' % os.getpid(),
                                       context=self._context, enable_rosout=False,
                                       start_parameter_services=False)
        self._lock = threading.Lock()
        self._heard = {}   # (fqn, host, pid) -> identity dict, from /diagnostics
        self._viewers = {}   # (host, pid) -> (page URL, Foxglove URL), from /diagnostics
        self._node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                       DIAGNOSTICS_QOS)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._spinner = threading.Thread(target=self._spin, name='probe', daemon=True)
        self._spinner.start()

    def _spin(self):
        while self._context.ok():
            try:
                self._executor.spin_once(timeout_sec=0.1)
            except Exception:  # noqa: B902  shutting down under us
                return

    def _on_diagnostics(self, array):
        from dragon_ros.diagnostics import viewer_addresses
        from dragon_ros.namesakes import status_identities
        with self._lock:
            for who in status_identities(array):
                self._heard[(who['node'], who['host'], who['pid'])] = who
            for viewer in viewer_addresses(array):
                self._viewers[(viewer.get('host'), viewer.get('pid'))] = (
                    viewer['page_url'], viewer['foxglove_url'])

    def __call__(self, name):
        with self._lock:
            return (name, self._namespace) in self._node.get_node_names_and_namespaces()

    def twice_in_graph(self, names):
        """Return the fully qualified names of ``names`` the ROS graph lists more than once."""
        with self._lock:
            listed = self._node.get_node_names_and_namespaces()
        return sorted('%s/%s' % (self._namespace, name) for name in set(names)
                      if listed.count((name, self._namespace)) > 1)

    def heard_from(self, pids):
        """Return the fully qualified names of our nodes (``pids``) heard on /diagnostics."""
        host = socket.gethostname()
        with self._lock:
            return {who['node'] for who in self._heard.values()
                    if who['host'] == host and who['pid'].isdigit() and int(who['pid']) in pids}

    def viewer_addresses(self, pids):
        """Return (page URL, Foxglove WebSocket URL) of our viewer (one of ``pids``), or None."""
        host = socket.gethostname()
        with self._lock:
            return next((urls for (where, pid), urls in self._viewers.items()
                         if where == host and str(pid).isdigit() and int(pid) in pids), None)

    def strangers(self, pids, before=None):
        """
        Name the nodes under the namespace heard on /diagnostics that are not ``pids``.

        ``before`` (UNIX s): only those started before it, i.e. of a graph that was there first.
        """
        from dragon_ros.namesakes import strangers
        with self._lock:
            heard = list(self._heard.values())
        return strangers(heard, self._namespace, set(pids), socket.gethostname(), before)

    def close(self):
        """Destroy the node and shut the context down."""
        with self._lock:
            self._rclpy.try_shutdown(context=self._context)
        self._spinner.join(1.0)
        self._executor.shutdown()
        self._node.destroy_node()


def reporting(probe, own, statuses):
    """
    Whether every node was heard on /diagnostics and no name of theirs is in the graph twice.

    A node of another graph under our namespace is usually heard on /diagnostics before ours
    are; on a loaded machine it can be heard later (seen: ours after 2.2 s, the other graph's
    not yet), but the graph already lists its name a second time. Both need the other graph's
    participants discovered, which can take one DDS announcement period (seen: "graph up" 1.8
    s after start, the running graph heard 0.3 s later), so "up" also waits until the probe has
    listened for ``DISCOVERY_SETTLE_S``: a stranger is heard and refused first, and "up" is
    never said beside someone else's graph.
    """
    if probe is None:
        return True
    if time.monotonic() - probe.created < DISCOVERY_SETTLE_S:
        return False
    if probe.twice_in_graph([s.name for s in statuses]):
        return False
    return {NAMESPACE + '/' + s.name for s in statuses} <= probe.heard_from(own)
