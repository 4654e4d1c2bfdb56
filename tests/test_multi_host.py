"""
The graph across two hosts: two network namespaces of this machine joined by a veth pair.

Host A (10.231.7.1/24) runs the kinematics node, host B (10.231.7.2/24) the collision and planner
nodes; a probe on each host (``multi_host_probe.py``) counts what it receives. With discovery
across the subnet (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``) and with static peers
(``ROS_STATIC_PEERS`` = the other host) the contacts computed on B carry the stamps of poses
published on A, and a coil_in_limit call from A is answered from B; with the default LOCALHOST
range each host sees only its own nodes. Every packet stays inside the two namespaces (their
loopbacks and the veth); the namespaces are deleted at the end, after the processes in them.
Needs root and ``ip``; skipped with the reason otherwise. The message counts are printed.
"""

import json
import os
import shutil
import subprocess

from graph_helpers import RosProcess
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

ADDRESS = {'a': '10.231.7.1', 'b': '10.231.7.2'}
PROBE = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'multi_host_probe.py')
# Discovery across the veth takes about 1-3 s here: a probe stops as soon as it has seen what
# it waits for, so PROBE_S is only a liveness bound. ISOLATION_S: how long each host watches for
# the other's nodes after it has seen its own.
PROBE_S = liveness_s(3.0)
ISOLATION_S = 30.0
WANT = 20
ALL_NODES = 'kinematics,collision,planner'


def _ip(*args):
    return subprocess.run(('ip',) + args, capture_output=True, text=True, timeout=liveness_s(0.3))


@pytest.fixture
def hosts():
    """Two namespaces joined by a veth pair: {'a': name, 'b': name}; deleted afterwards."""
    if shutil.which('ip') is None or os.geteuid() != 0:
        pytest.skip('needs root and iproute2 to create network namespaces')
    names = {h: 'dragon_%s_%d' % (h, os.getpid()) for h in 'ab'}
    made = []
    try:
        for host, name in names.items():
            result = _ip('netns', 'add', name)
            if result.returncode != 0:
                pytest.skip('cannot create a network namespace: %s' % result.stderr.strip())
            made.append(name)
        steps = [('-n', names['a'], 'link', 'add', 'veth_a', 'type', 'veth', 'peer', 'name',
                  'veth_b', 'netns', names['b'])]
        for host, name in names.items():
            dev = 'veth_' + host
            steps += [('-n', name, 'addr', 'add', ADDRESS[host] + '/24', 'dev', dev),
                      ('-n', name, 'link', 'set', 'lo', 'up'),
                      ('-n', name, 'link', 'set', dev, 'up', 'multicast', 'on'),
                      ('-n', name, 'route', 'add', '224.0.0.0/4', 'dev', dev)]
        for step in steps:
            result = _ip(*step)
            if result.returncode != 0:
                pytest.skip('cannot set up the veth pair (ip %s): %s'
                            % (' '.join(step), result.stderr.strip()))
        yield names
    finally:
        for name in made:
            _ip('netns', 'del', name)


def _env(**variables):
    env = os.environ.copy()
    env.pop('ROS_STATIC_PEERS', None)
    env.update(variables)
    return env


MODES = {
    'subnet': ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'},
               {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}),
    'static_peers': ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                      'ROS_STATIC_PEERS': ADDRESS['b']},
                     {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                      'ROS_STATIC_PEERS': ADDRESS['a']}),
    'localhost': ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
                  {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}),
}


def _run(hosts, mode, want_nodes, want_contacts=WANT, linger=0.0):
    """Start the nodes on both hosts and a probe on each; return what each probe saw."""
    env_a, env_b = (_env(**v) for v in MODES[mode])
    on = {h: ('ip', 'netns', 'exec', hosts[h]) for h in 'ab'}
    started = []
    try:
        started.append(RosProcess('dragon_kinematics', 'kinematics_node', '-p',
                                  'publish_rate_hz:=10.0', env=env_a, prefix=on['a']))
        for package, exe in (('dragon_collision', 'collision_node'),
                             ('dragon_planner', 'planner_node')):
            started.append(RosProcess(package, exe, env=env_b, prefix=on['b']))
        probes = {}
        # A calls the planner (on B) whenever it sees it, and waits for the answer when the
        # hosts should see each other.
        call_a = ('--call', '--want-answer') if want_contacts else ('--call',)
        for host, env, call in (('a', env_a, call_a), ('b', env_b, ())):
            probes[host] = RosProcess.script(
                PROBE, '--seconds', str(PROBE_S + linger), '--want-contacts', str(want_contacts),
                '--want-nodes', want_nodes[host], '--linger', str(linger), *call, env=env,
                prefix=on[host])
            started.append(probes[host])
        seen = {}
        for host, probe in probes.items():
            code, output = probe.wait(PROBE_S + linger + liveness_s(0.3))
            lines = [ln for ln in output.splitlines() if ln.startswith('PROBE ')]
            assert code == 0 and lines, output
            seen[host] = json.loads(lines[-1][len('PROBE '):])
        for proc in started[:3]:
            code, _, output = proc.interrupt()
            assert code == 0, '%s: %s' % (proc.name, output)
        return seen
    finally:
        for proc in started:
            proc.stop()


def _show(capsys, mode, seen):
    with capsys.disabled():
        for host in 'ab':
            s = seen[host]
            print('\nmulti-host %s, host %s (%s): nodes %s; handle_poses %d, contacts %d (%d with '
                  'the stamp of a pose seen here); coil_in_limit answer %s'
                  % (mode, host.upper(), ADDRESS[host], ', '.join(s['nodes']), s['poses'],
                     s['contacts'], s['contacts_of_our_poses'], s['answer']))


@pytest.mark.parametrize('mode', ['subnet', 'static_peers'])
def test_graph_spans_two_hosts(hosts, mode, capsys):
    seen = _run(hosts, mode, {'a': ALL_NODES, 'b': ALL_NODES})
    _show(capsys, mode, seen)
    a, b = seen['a'], seen['b']
    assert {'kinematics', 'collision', 'planner'} <= set(a['nodes']) <= set(b['nodes']) | {
        'kinematics'}
    assert 'kinematics' in b['nodes']
    # Poses published on A reach B, B's collision node checks them, its contacts come back to A.
    assert b['poses'] >= WANT and b['contacts_of_our_poses'] >= WANT
    assert a['contacts_of_our_poses'] >= WANT
    # The planner on B answered A's call: the contest's coil-in limit, benches 0 and 8.
    answer = a['answer']
    assert answer is not None and answer['success'], answer
    assert (answer['bench_a'], answer['bench_b']) == (0, 8)
    assert answer['time'] == pytest.approx(412.473838, abs=1e-6)


def test_default_localhost_range_keeps_the_hosts_apart(hosts, capsys):
    seen = _run(hosts, 'localhost', {'a': 'kinematics', 'b': 'collision,planner'},
                want_contacts=0, linger=ISOLATION_S)
    _show(capsys, 'localhost', seen)
    a, b = seen['a'], seen['b']
    # Each host discovers its own nodes (so discovery works) and none of the other host's.
    assert a['nodes'] == ['kinematics'] and a['poses'] > 0
    assert sorted(b['nodes']) == ['collision', 'planner']
    assert a['contacts'] == 0 and a['answer'] is None
    assert b['poses'] == 0 and b['contacts'] == 0
