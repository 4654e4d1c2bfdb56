"""
Exposure: by default nothing the start script launches leaves loopback.

Every process below ``dragon_bringup`` (found through /proc/<pid>/task/*/children) must run with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and this run's ROS_DOMAIN_ID, read from its
/proc/<pid>/environ, also when the start script itself was started with the variable unset. A
value the user set on purpose (SUBNET) must reach the children unchanged: that case is checked on
the environment the start script builds for its children, without starting anything, so that no
discovery traffic ever leaves this machine from a test.
"""

import os

from liveness import liveness_s
import pytest
from reliability_helpers import Bringup, descendants, environ_of, record_figure

pytestmark = pytest.mark.graph

NODES = ('kinematics', 'collision', 'planner', 'recorder')
RANGE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'


@pytest.mark.parametrize('discovery', ['LOCALHOST', None], ids=['set', 'unset'])
def test_every_child_runs_on_loopback_in_the_run_domain(tmp_path, discovery):
    env = os.environ.copy()
    env.pop(RANGE, None)
    if discovery is not None:
        env[RANGE] = discovery
    # Safe to start even when unset: the start script's own probe defaults to LOCALHOST too.
    script = Bringup('--record', str(tmp_path / 'bag'), '--quiet', env=env)
    try:
        pids = script.wait_nodes(NODES, liveness_s(3.0))
        assert pids is not None, script.output()[-4000:]
        children = descendants(script.pid)
        assert set(pids.values()) <= set(children)
        checked = 0
        for pid in children:
            child_env = environ_of(pid)
            if child_env is None:  # exited meanwhile
                continue
            checked += 1
            assert child_env.get(RANGE) == 'LOCALHOST', (pid, child_env.get(RANGE))
            assert child_env.get('ROS_DOMAIN_ID') == os.environ['ROS_DOMAIN_ID'], pid
        assert checked >= len(NODES)
        record_figure('exposure: children checked with %s %s' % (RANGE, discovery or 'unset'),
                      '%d processes, all LOCALHOST, domain %s' % (checked,
                                                                  os.environ['ROS_DOMAIN_ID']))
        code, seconds = script.interrupt()
        assert code == 0, script.output()[-4000:]
    finally:
        script.kill()


@pytest.mark.parametrize('user_value', ['SUBNET', 'OFF', 'SYSTEM_DEFAULT'])
def test_a_user_set_discovery_range_is_respected(user_value):
    from dragon_bringup.processes import child_env
    base = {'PATH': os.environ['PATH'], RANGE: user_value, 'ROS_DOMAIN_ID': '42'}
    built = child_env(base)
    assert built[RANGE] == user_value
    assert built['ROS_DOMAIN_ID'] == '42'
    assert base[RANGE] == user_value  # the caller's mapping is not changed either


def test_unset_discovery_range_becomes_localhost_for_children():
    from dragon_bringup.processes import child_env
    built = child_env({'PATH': os.environ['PATH'], 'ROS_DOMAIN_ID': '42'})
    assert built[RANGE] == 'LOCALHOST' and built['ROS_DOMAIN_ID'] == '42'
