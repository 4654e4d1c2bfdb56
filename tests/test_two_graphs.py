"""
Two graphs in one namespace and domain (D9 of #25): the second is refused, never interleaved.

Each node says who it is on /diagnostics (fully qualified name, host, pid); the start script
will not report "graph up" beside nodes of another process under /dragon, and a node started by
hand beside a running graph reports the namesake as an ERROR that names the other's pid.
"""

import re
import socket

from graph_helpers import Bringup, RosProcess, wait_for
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph


def _wait_up(proc, timeout):
    return wait_for(lambda: 'graph up' in proc.output() or proc.popen.poll() is not None,
                    timeout, None)


def test_a_second_graph_in_the_same_namespace_is_refused_with_the_first_ones_pids():
    first = Bringup('--no-planner')
    second = None
    try:
        assert _wait_up(first, liveness_s(3.0)) and 'graph up' in first.output(), first.output()
        firsts = {name: first.pids(name)[-1] for name in ('kinematics', 'collision')}
        second = Bringup('--no-planner')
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
