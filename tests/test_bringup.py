"""
The start script and its process supervisor.

First the pure supervisor (dragon_bringup.supervisor.Supervisor) with dummy ``python -c``
children whose behaviour is known (run forever, log their signals, ignore signals, crash, exit
with a configuration error): readiness, restart backoff, giving up with the child's last stderr
lines, stop order and escalation, no orphans when the supervisor is SIGKILLed. Then the real
``dragon_bringup`` executable: the graph appears in this process's view of the ROS graph, a
SIGKILLed node is restarted, SIGINT brings everything down within 5 s with exit code 0 and a bag
that reads back, and a missing package or a crashing node makes it give up with a non-zero exit.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

from graph_helpers import Bringup, STOP_BOUND_S, wait_for, wait_recorded
from liveness import liveness_s
import pytest
import yaml

PY = sys.executable
FOREVER = 'import time\nwhile True:\n    time.sleep(0.05)\n'
# argv: log file, name. Logs "start"/"stop" with a time; exits 0 on SIGINT.
LOGGED = textwrap.dedent("""
    import signal, sys, time
    log, name = sys.argv[1], sys.argv[2]
    def write(word):
        with open(log, 'a') as f:
            f.write('%s %s %.6f\\n' % (word, name, time.time()))
    def on_int(*_):
        write('stop')
        sys.exit(0)
    signal.signal(signal.SIGINT, on_int)
    write('start')
    while True:
        time.sleep(0.01)
""")
# argv: a file it creates once both signals are ignored.
STUBBORN = ('import signal, sys, time\n'
            'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
            'signal.signal(signal.SIGTERM, signal.SIG_IGN)\n'
            'open(sys.argv[1], "w").close()\n'
            'print("ready", flush=True)\n'
            'while True:\n    time.sleep(0.05)\n')
# argv: log file. Logs its start time, says why on stderr, dies.
CRASH = ('import sys, time\n'
         'open(sys.argv[1], "a").write("%.6f\\n" % time.time())\n'
         'print("boom: no such scenario", file=sys.stderr)\n'
         'sys.exit(4)\n')


def _graph(specs, **kwargs):
    from dragon_bringup.supervisor import RestartPolicy, Supervisor
    policy = kwargs.pop('policy', RestartPolicy(ready_after_s=0.2))
    events = []
    graph = Supervisor(specs, policy, on_event=lambda name, msg: events.append((name, msg)),
                       **kwargs)
    return graph, events


def _spec(name, code, *args, group=0):
    from dragon_bringup.supervisor import ChildSpec
    return ChildSpec(name, (PY, '-c', code) + tuple(args), stop_group=group)


def _all_up(graph):
    """Whether every child is up, as the start script reads it from ``status()``."""
    return all(s.state == 'up' for s in graph.status())


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open('/proc/%d/stat' % pid) as stat:  # a zombie is not alive
        return stat.read().split(')')[-1].split()[0] != 'Z'


# --- the supervisor with dummy children ----------------------------------------------------

def test_policy_backoff_and_validation():
    from dragon_bringup.supervisor import RestartPolicy
    policy = RestartPolicy(backoff_s=0.5, backoff_factor=2.0, max_backoff_s=3.0)
    assert [policy.delay_s(k) for k in (1, 2, 3, 4, 5)] == [0.5, 1.0, 2.0, 3.0, 3.0]
    for bad in ({'backoff_s': -1.0}, {'backoff_factor': 0.5}, {'max_failures': 0},
                {'window_s': float('nan')}, {'ready_after_s': float('inf')}):
        with pytest.raises(ValueError):
            RestartPolicy(**bad)


def test_up_restart_after_sigkill_and_stop_order(tmp_path):
    log = tmp_path / 'log'
    graph, events = _graph([_spec('node_a', LOGGED, log, 'node_a'),
                            _spec('node_b', LOGGED, log, 'node_b'),
                            _spec('rec', LOGGED, log, 'rec', group=1)])
    graph.start()
    assert wait_for(lambda: _all_up(graph), liveness_s(0.1)), graph.status()

    def started(name):
        text = log.read_text() if log.exists() else ''
        return sum(line.split()[:2] == ['start', name] for line in text.splitlines())
    # 'up' means alive for 0.2 s; a loaded machine may still be importing site by then, before
    # the SIGINT handler: a stop then would end a child with KeyboardInterrupt (exit code 1).
    assert wait_for(lambda: all(started(n) == 1 for n in ('node_a', 'node_b', 'rec')),
                    liveness_s(0.1))
    first = {s.name: s.pid for s in graph.status()}
    assert all(_alive(pid) for pid in first.values())
    os.kill(first['node_b'], signal.SIGKILL)
    assert wait_for(lambda: graph.status()[1].restarts == 1 and graph.status()[1].state == 'up',
                    liveness_s(0.1))
    assert wait_for(lambda: started('node_b') == 2, liveness_s(0.1))
    second = graph.status()[1]
    assert second.pid != first['node_b'] and _alive(second.pid)
    assert second.last_exit_code == -signal.SIGKILL
    assert graph.status()[0].restarts == 0
    t0 = time.monotonic()
    codes = graph.stop(5.0)
    # Liveness only: clean exits (codes 0, not -9) show nobody needed the 5 s escalation.
    assert time.monotonic() - t0 < 5.0 + liveness_s(0.05)
    assert codes == {'node_a': 0, 'node_b': 0, 'rec': 0}
    assert all(s.state == 'stopped' and s.pid is None for s in graph.status())
    stops = {line.split()[1]: float(line.split()[2]) for line in log.read_text().splitlines()
             if line.startswith('stop')}
    assert stops['rec'] >= max(stops['node_a'], stops['node_b'])  # the recorder goes last
    assert ('node_b', 'exited with code -9; restarting in 0.5 s') in events


def test_escalates_to_sigkill_within_the_timeout(tmp_path):
    ignoring = tmp_path / 'ignoring'
    graph, _ = _graph([_spec('stubborn', STUBBORN, str(ignoring))])
    graph.start()
    assert wait_for(lambda: _all_up(graph), liveness_s(0.1))
    assert wait_for(ignoring.exists, liveness_s(0.1))  # both signals ignored by now
    t0 = time.monotonic()
    codes = graph.stop(2.0)
    # It escalates within its 2 s grace; the escalation's own time is liveness.
    assert time.monotonic() - t0 < 2.0 + liveness_s(0.05)
    assert codes == {'stubborn': -signal.SIGKILL}, (_, graph.status())


def test_crashing_child_backs_off_then_gives_up_with_its_stderr(tmp_path):
    from dragon_bringup.supervisor import RestartPolicy
    log = tmp_path / 'starts'
    policy = RestartPolicy(backoff_s=0.2, backoff_factor=2.0, max_failures=3, window_s=30.0,
                           ready_after_s=5.0)
    graph, events = _graph([_spec('crasher', CRASH, log), _spec('fine', FOREVER)],
                           policy=policy)
    graph.start()
    assert wait_for(graph.failed, 20.0)
    assert not _all_up(graph)
    crasher = graph.status()[0]
    assert crasher.state == 'failed' and crasher.restarts == 2 and crasher.last_exit_code == 4
    assert 'died 3 times within 30 s' in crasher.reason
    assert 'boom: no such scenario' in crasher.reason
    starts = [float(t) for t in log.read_text().split()]
    assert len(starts) == 3
    gaps = [b - a for a, b in zip(starts, starts[1:])]
    assert gaps[0] >= 0.2 and gaps[1] >= 0.4  # backoff 0.2 s then 0.4 s (+ start-up time)
    assert graph.status()[1].state in ('starting', 'up')
    graph.stop(3.0)
    assert [e for e in events if e[0] == 'crasher'][-1][1].startswith('FAILED: died 3 times')


def test_a_child_that_ends_for_good_is_not_restarted_and_the_others_go_on(tmp_path):
    """Exit code 3 (the recorder on a full disk): ended, not failed; no restart, no give-up."""
    log = tmp_path / 'log'
    ends = ('import sys\nopen(sys.argv[1], "a").write("start\\n")\n'
            'print("the disk of /x is full", file=sys.stderr)\nsys.exit(3)\n')
    graph, events = _graph([_spec('recorder', ends, log), _spec('fine', FOREVER)])
    graph.start()
    try:
        assert wait_for(graph.ended, 10.0)
        time.sleep(1.0)   # longer than the first backoff (0.5 s): a restart would be there
        recorder, fine = graph.status()
        assert recorder.state == 'ended' and recorder.restarts == 0, recorder
        assert recorder.last_exit_code == 3 and 'the disk of /x is full' in recorder.reason
        assert log.read_text() == 'start\n' and not graph.failed()
        assert fine.state == 'up' and _alive(fine.pid)
    finally:
        graph.stop(3.0)
    assert any(name == 'recorder' and message.startswith('ENDED: exited with code 3')
               for name, message in events), events


def test_configuration_error_is_not_restarted():
    graph, _ = _graph([_spec('config', 'import sys; sys.exit(2)')])
    graph.start()
    assert wait_for(graph.failed, 10.0)
    status = graph.status()[0]
    assert status.restarts == 0 and 'configuration error' in status.reason
    graph.stop(1.0)


def test_missing_executable_and_bad_specs(tmp_path):
    from dragon_bringup.supervisor import ChildSpec, GraphError, Supervisor
    graph = Supervisor([ChildSpec('ghost', (str(tmp_path / 'no_such_node'),))])
    with pytest.raises(GraphError, match='ghost'):
        graph.start()
    with pytest.raises(ValueError):
        Supervisor([ChildSpec('a', (PY,)), ChildSpec('a', (PY,))])
    with pytest.raises(ValueError):
        ChildSpec('a', ())


def test_probe_decides_when_a_child_is_up(tmp_path):
    flag = tmp_path / 'flag'
    graph, _ = _graph([_spec('probed', FOREVER)], probe=lambda name: flag.exists())
    graph.start()
    time.sleep(0.6)
    assert graph.status()[0].state == 'starting'  # alive, but the probe says no
    flag.touch()
    assert wait_for(lambda: _all_up(graph), liveness_s(0.1))
    graph.stop(2.0)


SUPERVISOR = textwrap.dedent("""
    import sys, time
    from dragon_bringup.supervisor import ChildSpec, Supervisor
    graph = Supervisor([ChildSpec('child', (sys.executable, '-c', %r))], on_event=None).start()
    while not graph.status()[0].pid:
        time.sleep(0.01)
    print(graph.status()[0].pid, flush=True)
    time.sleep(60)
""" % FOREVER)


def test_sigkilled_supervisor_leaves_no_orphans():
    supervisor = subprocess.Popen([PY, '-c', SUPERVISOR], stdout=subprocess.PIPE, text=True)
    try:
        child = int(supervisor.stdout.readline())
        assert _alive(child)
        supervisor.kill()
        supervisor.wait(liveness_s(0.1))
        assert wait_for(lambda: not _alive(child), liveness_s(0.1))
    finally:
        supervisor.kill()
        supervisor.stdout.close()


def test_children_discover_on_loopback_unless_the_user_chose_a_range():
    from dragon_bringup.processes import child_env
    for value in (None, '', '  '):
        base = {'PATH': '/bin'} if value is None else {'PATH': '/bin',
                                                       'ROS_AUTOMATIC_DISCOVERY_RANGE': value}
        assert child_env(base)['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert child_env({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})[
        'ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'


def test_section_keys_match_as_rcl_wildcards():
    from dragon_ros.params_layers import node_matches
    fqn = '/dragon/kinematics'
    for key in ('/**', '/**/kinematics', '/dragon/kinematics', 'kinematics', '/*/kinematics',
                '/dragon/*', '/**/kin*'):
        assert node_matches(key, fqn), key
    for key in ('/other/kinematics', '/**/planner', '/kinematics', '/dragon/kinematics/x'):
        assert not node_matches(key, fqn), key


def test_layers_later_wins_and_values_read_as_yaml(tmp_path):
    from dragon_ros.params_layers import dump_sections, layered_params, load_params_file
    first = tmp_path / 'first.yaml'
    first.write_text('/**:\n  ros__parameters:\n    a: 1\n    nested: {x: 1, y: 1}\n'
                     '/**/planner:\n  ros__parameters:\n    a: 7\n')
    second = tmp_path / 'second.yaml'
    second.write_text('/dragon/kinematics:\n  ros__parameters:\n    a: 2\n    nested: {y: 2}\n')
    files = [load_params_file(first), load_params_file(second)]
    merged = layered_params('/dragon/kinematics', files, ['b:=[1, 2]', 'c:="007"', 'd:=true'])
    assert merged == {'a': 2, 'nested': {'x': 1, 'y': 2}, 'b': [1, 2], 'c': '007', 'd': True}
    assert layered_params('/dragon/planner', files, ['a:=8'])['a'] == 8
    text = dump_sections({'/dragon/kinematics': merged, '/dragon/planner': {}})
    assert yaml.safe_load(text) == {'/dragon/kinematics': {'ros__parameters': merged}}
    bad = tmp_path / 'bad.yaml'
    for content in ('[1, 2]', '/**: 3', '/**:\n  ros__parameters: [1]', 'a: [unclosed'):
        bad.write_text(content)
        with pytest.raises(ValueError, match='parameters file'):
            load_params_file(bad)
    with pytest.raises(ValueError):
        layered_params('/dragon/kinematics', [], ['no_assignment'])


PARAM_PRINTER = textwrap.dedent("""
    import sys
    import rclpy
    rclpy.init(args=sys.argv)
    node = rclpy.create_node('kinematics')
    for name, default in (('scenario', ''), ('head_length', 0.0), ('time_scale', 0.0)):
        print(name, node.declare_parameter(name, default).value)
""")


def test_a_plain_p_beats_the_shared_yaml():
    """For anyone who starts a node by hand with dragon.yaml: '-p' must win, '/**' applies."""
    from dragon_bringup.processes import shared_params_file
    out = subprocess.run([PY, '-c', PARAM_PRINTER, '--ros-args', '-r', '__ns:=/dragon',
                          '--params-file', shared_params_file(), '-p', 'scenario:=turnaround'],
                         capture_output=True, text=True, timeout=liveness_s(3.0)).stdout
    assert out.split('\n')[:3] == ['scenario turnaround', 'head_length 3.41', 'time_scale 1.0']


# --- the dragon_bringup executable ---------------------------------------------------------

@pytest.fixture
def bringup():
    started = []

    def start(*args, **kwargs):
        started.append(Bringup(*args, **kwargs))
        return started[-1]
    yield start
    for proc in started:
        proc.close()


@pytest.mark.graph
def test_a_bag_its_recorder_could_not_close_is_readable_once_the_graph_is_down(tmp_path,
                                                                               ros_node, bringup):
    """
    The recorder dies (kill -9) and is given up on: its bag reads back with its frames.

    Every flush ends the MCAP file with a footer, so the bag needs no repair to open; if a kill
    cut a flush short, the stopping script repairs it and says so.
    """
    from rosbags.rosbag2 import Reader
    node, executor = ros_node
    bag = tmp_path / 'bag'
    proc = bringup('--record', str(bag), '--max-failures', '1', '--no-planner', '--quiet')
    assert wait_recorded(node, executor, '/dragon/handle_poses', liveness_s(3.0)), proc.output()
    time.sleep(1.5)   # past the recorder's next flush (1 s): those frames must survive
    os.kill(proc.pids('recorder')[-1], signal.SIGKILL)
    # Given up on after one death: the script stops the graph and exits 1.
    try:
        code = proc.popen.wait(liveness_s(0.3))
    except subprocess.TimeoutExpired:
        code = None
    assert code == 1, proc.output()
    assert 'could not repair' not in proc.output(), proc.output()
    with Reader(bag) as reader:
        frames = sum(1 for c, _, _ in reader.messages() if c.topic == '/dragon/handle_poses')
    assert frames > 0, proc.output()


@pytest.mark.graph
def test_graph_comes_up_restarts_a_killed_node_and_stops_on_sigint(tmp_path, ros_node,
                                                                   bringup):
    from rosbags.rosbag2 import Reader
    node, executor = ros_node
    bag = tmp_path / 'bag'
    proc = bringup('--record', str(bag), '--time-scale', '2.0', '--quiet')
    names = ('kinematics', 'collision', 'planner', 'recorder')
    assert wait_for(lambda: proc.popen.poll() is not None or all(
        (name, '/dragon') in node.get_node_names_and_namespaces() for name in names),
        liveness_s(3.0), executor), proc.output()
    assert proc.popen.poll() is None, proc.output()
    assert wait_for(lambda: 'graph up' in proc.output(), liveness_s(3.0)), proc.output()
    kinematics = proc.pids('kinematics')[0]
    environ = open('/proc/%d/environ' % kinematics, 'rb').read().split(b'\0')
    assert b'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in environ
    cmdline = open('/proc/%d/cmdline' % kinematics, 'rb').read().split(b'\0')
    assert b'__ns:=/dragon' in cmdline
    os.kill(kinematics, signal.SIGKILL)
    assert wait_for(lambda: len(proc.pids('kinematics')) == 2, liveness_s(3.0)), proc.output()
    restarted = proc.pids('kinematics')[1]
    assert wait_for(lambda: 'kinematics up (pid %d)' % restarted in proc.output(), liveness_s(3.0))
    assert _alive(restarted) and proc.popen.poll() is None
    # The restarted node holds its first frame until the collision node and the recorder (by
    # name: this test's subscriber does not count) have matched it; the bag's frames are what the
    # recorder says it wrote (its diagnostics), not what this test saw.
    from geometry_msgs.msg import PoseArray
    frames = []
    node.create_subscription(PoseArray, '/dragon/handle_poses', frames.append, 10, raw=True)
    assert wait_for(lambda: len(frames) >= 3, liveness_s(3.0), executor), proc.output()
    assert wait_recorded(node, executor, '/dragon/handle_poses', liveness_s(3.0)), proc.output()
    children = [proc.pids(n)[-1] for n in ('kinematics', 'collision', 'planner', 'recorder')]
    code, seconds = proc.interrupt()
    assert code == 0, proc.output()
    assert seconds < STOP_BOUND_S
    assert not any(_alive(pid) for pid in children)
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts.get('/dragon/handle_poses', 0) > 0, (counts, proc.output())
    assert counts.get('/dragon/dragon_state', 0) > 0, counts


@pytest.mark.graph
def test_parameter_layers_and_duration(tmp_path, ros_node, bringup):
    """Shared YAML, then --params FILE, then the options: each later layer wins."""
    from rclpy.parameter_client import AsyncParameterClient
    node, executor = ros_node
    user = tmp_path / 'user.yaml'
    # '/**' first: rcl alone would let dragon.yaml's '/**/kinematics' section beat this file.
    user.write_text('/**:\n  ros__parameters:\n    publish_rate_hz: 20.0\n'
                    '/**/kinematics:\n  ros__parameters:\n    time_scale: 5.0\n')
    proc = bringup('--no-collision', '--no-planner', '--duration', '6', '--params', str(user),
                   '--time-scale', '3', '--scenario', 'turnaround', '-p', 'kinematics.loop:=true')
    client = AsyncParameterClient(node, '/dragon/kinematics')  # destroyed with the node
    assert client.wait_for_services(liveness_s(3.0)), proc.output()
    future = client.get_parameters(['head_length', 'frame_id', 'publish_rate_hz', 'time_scale',
                                    'scenario', 'loop'])
    executor.spin_until_future_complete(future, timeout_sec=liveness_s(0.1))
    values = [v.double_value or v.string_value or v.bool_value for v in future.result().values]
    # head_length / frame_id: shared file; publish_rate_hz: user file; the rest: options.
    assert values == [3.41, 'dragon', 20.0, 3.0, 'turnaround', True], proc.output()
    assert proc.popen.wait(liveness_s(3.0)) == 0, proc.output()
    out = proc.output()
    # Exit code 0 of the node: with rclpy's own signal handlers it was -11 (SIGSEGV in
    # destroy_node after the context had been shut down) in about 3 of 8 runs.
    assert 'duration of 6 s reached' in out and 'kinematics stopped (exit code 0)' in out, \
        'full output:\n' + out
    assert "is not a parameter of node 'kinematics'" not in out  # dragon.yaml has no typo


@pytest.mark.graph
def test_graph_up_waits_for_discovery_even_with_a_short_ready_timeout(bringup):
    """
    Say "graph up" DISCOVERY_SETTLE_S (4 s) after the start at the earliest.

    A 1 s --ready-timeout does not make the script say that nodes which are up did not appear.
    """
    from dragon_bringup.graph_probe import DISCOVERY_SETTLE_S
    proc = bringup('--no-collision', '--no-planner', '--ready-timeout', '1', '--duration', '1')
    assert proc.popen.wait(liveness_s(3.0)) == 0, proc.output()
    out = proc.output()
    late = out.split('not every node appeared', 1)
    if len(late) == 2:   # only true if a node really was not up yet (a very slow start)
        table = late[1].split('\n\n')[0]
        assert any(word in table for word in ('starting', 'restarting', 'failed')), out
    else:
        up_after = float(out.split('graph up in ', 1)[1].split(' s', 1)[0])
        # Counted from the children's start, a moment after the probe joined.
        assert up_after >= DISCOVERY_SETTLE_S - 0.5, out


@pytest.mark.graph
def test_sigkilled_bringup_takes_its_nodes_down_and_the_bag_is_closed(tmp_path, bringup):
    from rosbags.rosbag2 import Reader
    bag = tmp_path / 'bag'
    proc = bringup('--no-collision', '--no-planner', '--record', str(bag), '--quiet')
    assert wait_for(lambda: 'graph up' in proc.output() or proc.popen.poll() is not None,
                    liveness_s(3.0))
    assert proc.popen.poll() is None, proc.output()
    children = [proc.pids('kinematics')[0], proc.pids('recorder')[0]]
    mcap = bag / 'bag.mcap'
    # One flushed frame (a PoseArray of 224 poses is 12.6 kB) before the kill.
    assert wait_for(lambda: mcap.exists() and mcap.stat().st_size > 20000,
                    liveness_s(3.0)), proc.output()
    proc.popen.kill()
    proc.popen.wait(liveness_s(0.1))
    # PR_SET_DEATHSIG: each child gets SIGTERM, which the nodes treat like SIGINT.
    assert wait_for(lambda: not any(_alive(pid) for pid in children), liveness_s(0.1))
    assert (bag / 'metadata.yaml').exists()
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert sum(1 for _ in reader.messages()) == reader.message_count
    assert counts.get('/dragon/handle_poses', 0) > 0, counts


@pytest.mark.graph
def test_missing_package_exits_non_zero_before_starting_anything(bringup):
    env = dict(os.environ)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        p for p in env['AMENT_PREFIX_PATH'].split(os.pathsep) if 'dragon_planner' not in p)
    proc = bringup('--quiet', env=env)
    assert proc.popen.wait(liveness_s(3.0)) == 1, proc.output()
    assert "package 'dragon_planner' is not installed" in proc.output()
    assert 'started (pid' not in proc.output()


@pytest.mark.graph
def test_node_refusing_its_command_line_is_given_up_on_and_exits_non_zero(tmp_path, bringup):
    bad = tmp_path / 'bad.yaml'
    # Valid YAML, but rcl refuses a sequence of mixed types: rclpy.init fails in the node, which
    # says so in one line and exits 2 (a configuration error: restarting cannot help).
    bad.write_text('/**/kinematics:\n  ros__parameters:\n    publish_rate_hz: [1, a]\n')
    t0 = time.monotonic()
    proc = bringup('--no-collision', '--no-planner', '--params', str(bad), '--max-failures', '2')
    assert proc.popen.wait(liveness_s(3.0)) == 1, proc.output()
    out = proc.output()
    assert 'gave up on kinematics: exited with code 2 (configuration error)' in out
    assert 'kinematics: cannot initialise ROS' in out and 'Traceback' not in out
    assert 'last stderr:' in out
    assert time.monotonic() - t0 < liveness_s(3.0)


def test_an_existing_bag_is_refused_before_any_node_starts(tmp_path, bringup):
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'keep.txt').write_text('mine')
    proc = bringup('--no-collision', '--no-planner', '--record', str(bag), '--quiet')
    assert proc.popen.wait(liveness_s(3.0)) == 2, proc.output()
    out = proc.output()
    assert 'that path exists; add --overwrite' in out and 'started (pid' not in out, out
    assert (bag / 'keep.txt').read_text() == 'mine'


@pytest.mark.graph
def test_recorder_refusing_its_bag_fails_the_graph(tmp_path, bringup):
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'keep.txt').write_text('mine')
    # --overwrite replaces only a bag directory: the recorder refuses this one.
    proc = bringup('--no-collision', '--no-planner', '--record', str(bag), '--overwrite',
                   '--quiet')
    assert proc.popen.wait(liveness_s(3.0)) == 1, proc.output()
    assert 'recorder exited with code 2' in proc.output() or \
        'configuration error' in proc.output()
    assert (bag / 'keep.txt').read_text() == 'mine'


def test_bad_arguments_exit_with_code_2(bringup):
    for args in (['--duration', '-1'], ['-p', 'nobody.x:=1'], ['-p', 'kinematics.x'],
                 ['--time-scale', 'nan'], ['--scenario', 'sideways'], ['--storage', 'mcap'],
                 ['--max-failures', '0']):
        proc = bringup(*args)
        assert proc.popen.wait(liveness_s(3.0)) == 2, (args, proc.output())


@pytest.mark.parametrize('args,words', [
    (['--params', '/nonexistent/my_dragon.yaml'], 'cannot read parameters file'),
    (['-p', 'kinematics.width:=0.36'], "'width' is a key of the dragon, the same for every "
     'node: give it as -p width:=0.36'),
    (['-p', 'width:=-1.0'], 'width must be in [0.001, 10] m'),
    (['-p', 'qos_overrides./dragon/handle_posez.publisher.depth:=5'],
     'no topic /dragon/handle_posez in the graph (its topics: /dragon/contact_events'),
    (['-p', 'qos_overrides./dragon/handle_poses.publisher.durability:=volatile'],
     'durability is overridable only on /dragon/path'),
    (['-p', 'qos_overrides./dragon/handle_poses.publisher.depth:=0'],
     'depth must be an integer >= 1'),
    (['-p', 'qos_overrides./dragon/handle_poses.publisher.reliability:=best_effort'],
     'a best_effort publisher of /dragon/handle_poses reaches no reliable subscription, and '
     'collision subscribe reliably'),
])
def test_arguments_that_cannot_work_are_refused_before_any_node_starts(bringup, args, words):
    """#24: each mistake is named with the option to use, exit 2, no node started."""
    proc = bringup(*args)
    assert proc.popen.wait(liveness_s(3.0)) == 2, (args, proc.output())
    out = proc.output()
    assert words in out and 'started (pid' not in out, out


@pytest.mark.graph
def test_graph_wide_and_qos_overrides_reach_their_nodes(ros_node, bringup):
    """-p width:=... reaches every node; a qos override only the topic's publisher."""
    from reliability_helpers import get_parameters, RosSession
    session = RosSession('bringup_overrides')
    name = 'qos_overrides./dragon/handle_poses.publisher.depth'
    proc = bringup('--no-planner', '-p', 'width:=0.36', '-p', name + ':=7', '--quiet')
    try:
        assert wait_for(lambda: 'graph up' in proc.output() or proc.popen.poll() is not None,
                        liveness_s(3.0)), proc.output()
        assert 'graph up' in proc.output(), proc.output()
        kinematics = get_parameters(session, '/dragon/kinematics', ['width', name])
        collision = get_parameters(session, '/dragon/collision', ['width'])
        assert kinematics == {'width': 0.36, name: 7}, kinematics
        assert collision == {'width': 0.36}, collision
        assert 'is not a parameter of node' not in proc.output(), proc.output()
    finally:
        session.close()


@pytest.mark.graph
def test_a_best_effort_path_publisher_is_named_on_the_log_under_quiet(ros_node, bringup):
    """--quiet keeps warnings: a BEST_EFFORT path publisher meets no reader; the log says so."""
    from nav_msgs.msg import Path
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    node, executor = ros_node
    proc = bringup('--no-collision', '--no-planner', '--quiet', '--duration', '60')
    node.create_publisher(Path, '/dragon/path',
                          QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    expected = ('the subscription of /dragon/path met an endpoint with incompatible QoS '
                '(RELIABILITY')
    assert wait_for(lambda: expected in proc.output(), liveness_s(2.0), executor), proc.output()
    proc.close()
