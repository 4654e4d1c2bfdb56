"""
Two graphs in one namespace and domain (D9 of #25, F8/F10): the second is refused, never mixed.

On one host the start script takes a lock of its domain and namespace before any node starts
(``dragon_bringup.graph_lock``): of two start scripts started 0.2 s apart, one runs and the
other exits 1 naming the first's pid; a kill -9 of the holder frees the lock. Across hosts
(played here by a second start script with a lock directory of its own) each node says who it
is on /diagnostics (fully qualified name, host, pid); the start script will not report "graph
up" beside nodes of another process under /dragon, and a node started by hand beside a running
graph reports the namesake as an ERROR that names the other's pid.
"""

import os
import re
import signal
import socket
import subprocess
import sys
import time

from graph_helpers import Bringup, RosProcess, wait_for
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph


def _wait_up(proc, timeout):
    return wait_for(lambda: 'graph up' in proc.output() or proc.popen.poll() is not None,
                    timeout, None)


def test_two_start_scripts_started_together_one_runs_the_other_exits_1_naming_it():
    """Today's race: both ran for 15 s into the same topics, each exit 0 with a warning."""
    first = Bringup('--no-planner', '--quiet')
    time.sleep(0.2)
    second = Bringup('--no-planner', '--quiet')
    winner = first
    try:
        # Which one takes the lock is the kernel's choice (almost always the first).
        assert wait_for(lambda: any(p.popen.poll() is not None for p in (first, second)),
                        liveness_s(1.0)), (first.output(), second.output())
        loser, winner = ((first, second) if first.popen.poll() is not None
                         else (second, first))
        out = loser.output()
        assert loser.popen.wait(liveness_s(0.1)) == 1, out
        assert ('cannot start the graph: another graph runs under /dragon in ROS_DOMAIN_ID %s '
                'on this host: dragon_bringup pid %d' % (os.environ['ROS_DOMAIN_ID'],
                                                         winner.pid)) in out, out
        assert 'another ROS domain' in out and 'started (pid' not in out, out
        assert _wait_up(winner, liveness_s(3.0)) and 'graph up' in winner.output(), \
            winner.output()
    finally:
        code, _ = winner.interrupt()
        out = winner.output()
        first.close()
        second.close()
    assert code == 0, out


LOCK_HOLDER = ('import sys, time\nfrom dragon_bringup.graph_lock import take\n'
               'lock = take(sys.argv[1])\nprint("held", flush=True)\ntime.sleep(600)\n')


def test_the_lock_of_a_killed_holder_is_free_at_once(tmp_path):
    """A kill -9 leaves no stale lock: the kernel drops a flock with its last descriptor."""
    from dragon_bringup.graph_lock import GraphLocked, take
    env = dict(os.environ, DRAGON_GRAPH_LOCK_DIR=str(tmp_path))
    holder = subprocess.Popen([sys.executable, '-c', LOCK_HOLDER, '/lock_test'], env=env,
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        with pytest.raises(GraphLocked, match='dragon_bringup pid %d ' % holder.pid):
            take('/lock_test', env)
        take('/other_namespace', env).release()   # keyed by namespace too
        other = dict(env, ROS_DOMAIN_ID=str((int(env['ROS_DOMAIN_ID']) + 1) % 233))
        take('/lock_test', other).release()        # and by domain
        holder.send_signal(signal.SIGKILL)
        holder.wait(liveness_s(0.1))
        take('/lock_test', env).release()
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()


def test_a_graph_on_another_host_is_refused_with_the_first_ones_pids(tmp_path):
    """The second start script shares no lock (another host): discovery refuses it."""
    first = Bringup('--no-planner')
    second = None
    try:
        assert _wait_up(first, liveness_s(3.0)) and 'graph up' in first.output(), first.output()
        firsts = {name: first.pids(name)[-1] for name in ('kinematics', 'collision')}
        second = Bringup('--no-planner',
                         env=dict(os.environ, DRAGON_GRAPH_LOCK_DIR=str(tmp_path)))
        code = second.popen.wait(liveness_s(3.0))
        out = second.output()
        assert code == 1, out
        assert 'another graph runs under /dragon' in out and 'graph up' not in out, out
        # It names (at least) one of the first graph's nodes, as pid and host.
        assert any('/dragon/%s (pid %d on %s)' % (name, pid, socket.gethostname()) in out
                   for name, pid in firsts.items()), (firsts, out)
        assert first.popen.poll() is None, first.output()
    finally:
        if second is not None:
            second.close()
        code, _ = first.interrupt()
        out = first.output()
        first.close()
    assert code == 0, out


def test_a_node_beside_its_namesake_reports_it(ros_node):
    """A kinematics node started by hand beside another one: ERROR naming the other's pid."""
    from diagnostic_msgs.msg import DiagnosticArray
    node, executor = ros_node
    one = RosProcess('dragon_kinematics', 'kinematics_node', namespace='/twins')
    two = RosProcess('dragon_kinematics', 'kinematics_node', namespace='/twins')
    heard = []

    def on_array(array):
        for status in array.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name == 'kinematics: namesakes' and values.get('pid') == str(two.pid):
                heard.append((status.level, status.message))
    sub = node.create_subscription(DiagnosticArray, '/diagnostics', on_array, 10)
    try:
        assert wait_for(lambda: any(level == b'\x02' for level, _ in heard), liveness_s(0.5),
                        executor), (heard, two.output())
        message = next(m for level, m in heard if level == b'\x02')
        assert re.search(r'another node named /twins/kinematics runs in this domain: pid %d on '
                         % one.pid, message), message
        assert 'another node named /twins/kinematics runs in this ROS domain (pid %d' % one.pid \
            in two.output()
    finally:
        node.destroy_subscription(sub)
        one.stop()
        two.stop()
