"""
Two graphs in one namespace and domain: a node, or the start script, sees the other one.

Two ``dragon_bringup`` runs in one ROS domain put two nodes of each name under /dragon: their
frames interleave on the same topics and every contact is published twice, and ROS itself says
nothing. Every node therefore says who it is in each of its /diagnostics statuses (``identity``:
its fully qualified name, host and pid; ``diagnostics.Updater`` adds them), and listens there:
a status with its own fully qualified name from another process is a namesake
(``NamesakeWatch``: an ERROR status and an error log naming the other's host and pid). The
start script uses ``strangers`` on the statuses it hears to refuse to report a graph "up"
beside someone else's graph.

>>> who = {'node': '/dragon/kinematics', 'host': 'h', 'pid': '7', 'started': '100.0'}
>>> strangers([who], '/dragon', {8}, 'h'), strangers([who], '/dragon', {8}, 'h', before=90.0)
(['/dragon/kinematics (pid 7 on h)'], [])
>>> strangers([dict(who, node='/other/kinematics')], '/dragon', {8}, 'h')
[]
"""

import os
import socket
import time

from diagnostic_msgs.msg import DiagnosticArray

__all__ = ['NamesakeWatch', 'identity', 'status_identities', 'strangers', 'KEYS']

#: The identity keys of every status of the graph's nodes (started: the node's start, UNIX s).
KEYS = ('node', 'host', 'pid', 'started')
#: A namesake not heard for this long (s, steady clock) is gone.
FORGET_S = 5.0


def identity(node):
    """Return the node's fully qualified name, host, pid and start time (UNIX s), as strings."""
    return {'node': node.get_fully_qualified_name(), 'host': socket.gethostname(),
            'pid': str(os.getpid()), 'started': '%.3f' % time.time()}


def status_identities(array):
    """Return the identity dict of every status of a DiagnosticArray that carries one."""
    found = []
    for status in array.status:
        values = {kv.key: kv.value for kv in status.values if kv.key in KEYS}
        if len(values) == len(KEYS):
            found.append(values)
    return found


def strangers(identities, namespace, own_pids, host, before=None):
    """
    Name the nodes under ``namespace`` that are not ours (``own_pids`` on ``host``).

    ``identities``: dicts from ``status_identities``; ``before`` (UNIX s): only nodes started
    before it (the graph that was there first). Returns sorted 'fqn (pid P on H)' texts.
    """
    prefix = namespace.rstrip('/') + '/'
    out = set()
    for who in identities:
        if not who['node'].startswith(prefix):
            continue
        ours = who['host'] == host and who['pid'].isdigit() and int(who['pid']) in own_pids
        if before is not None and float(who['started']) >= before:
            continue
        if not ours:
            out.add('%s (pid %s on %s)' % (who['node'], who['pid'], who['host']))
    return sorted(out)


class NamesakeWatch:
    """
    Listen on /diagnostics for another process with this node's fully qualified name.

    ``status()`` is a diagnostics task: ERROR while a namesake was heard within ``FORGET_S``.
    """

    def __init__(self, node, qos):
        self._node = node
        self._own = identity(node)
        self._heard = {}   # (host, pid) -> steady time last heard
        node.create_subscription(DiagnosticArray, '/diagnostics', self._on_array, qos)

    def _on_array(self, array):
        for who in status_identities(array):
            key = (who['host'], who['pid'])
            if who['node'] != self._own['node'] or key == (self._own['host'], self._own['pid']):
                continue
            if key not in self._heard:
                self._node.get_logger().error(
                    'another node named %s runs in this ROS domain (pid %s on %s): two graphs '
                    'in one namespace mix their topics; stop one, or start it under another '
                    'namespace or ROS_DOMAIN_ID' % (who['node'], who['pid'], who['host']))
            self._heard[key] = time.monotonic()

    def others(self):
        """Return the (host, pid) of every namesake heard within ``FORGET_S``."""
        now = time.monotonic()
        return sorted(k for k, t in self._heard.items() if now - t <= FORGET_S)

    def status(self):
        """Diagnostics task: ERROR naming the namesakes, or OK."""
        others = self.others()
        if others:
            return 2, 'another node named %s runs in this domain: %s' % (
                self._own['node'], ', '.join('pid %s on %s' % (p, h) for h, p in others)), {}
        return 0, 'no other node named %s heard' % self._own['node'], {}
