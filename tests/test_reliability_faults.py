"""
Faults while the graph runs under the start script (``dragon_bringup --record BAG``).

``kill -9`` each node in turn: the start script restarts it, the others keep working (poses and
contacts keep arriving at an observer in this process), a restarted collision node checks the
next frame, and nothing the recorder received before a kill is missing from the bag (the
observer's handle_poses stamps between the bag's first message and the kill are all in it).
SIGINT to the start script during a long GA request brings everything down within 5 s. A full
disk under the recorder (a 2 MB tmpfs) ends the recording for good, the others play on, and the
start script runs its whole --duration. The faults injected are counted in this run's
reliability figures (reliability_helpers).
"""

import os
import signal
import time

import bag_readers
from graph_helpers import STOP_BOUND_S, wait_for, wait_recorded
from liveness import liveness_s
import pytest
from reliability_helpers import Bringup, header_stamp, is_alive, read_bag, record_figure
from reliability_helpers import RosSession

pytestmark = pytest.mark.graph

FAULTS = []
# handle_poses stamps the observer had received before each kill -9, by victim.
BEFORE_KILL = {}
KILL_WALL_TIMES = {}
NODES = ('kinematics', 'collision', 'planner', 'recorder')
RECORDER_FLUSH_S = 1.0  # flush_period_s of the shared dragon.yaml
POSES, CONTACTS = '/dragon/handle_poses', '/dragon/contacts'


@pytest.fixture(scope='module', autouse=True)
def _report_faults():
    yield
    record_figure('faults injected', '%d (%s)' % (len(FAULTS), ', '.join(FAULTS)))


@pytest.fixture(scope='module')
def observer():
    """Count handle_poses and contacts arrivals here: {topic: [(arrival s, stamp), ...]}."""
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    session = RosSession('faults_observer')
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    seen = {POSES: [], CONTACTS: []}
    for topic, msg_type in ((POSES, PoseArray), (CONTACTS, ContactArray)):
        session.node.create_subscription(
            msg_type, topic,
            lambda data, topic=topic: seen[topic].append((time.monotonic(), header_stamp(data))),
            qos, raw=True)
    yield session, seen
    session.close()


def _arrivals_after(seen, topic, since):
    return [stamp for arrival, stamp in seen[topic] if arrival > since]


def _keeps_arriving(session, seen, topic, since, count=5, timeout=None):
    timeout = liveness_s(0.3) if timeout is None else timeout
    return wait_for(lambda: len(_arrivals_after(seen, topic, since)) >= count, timeout,
                    session.executor)


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    bag = str(tmp_path_factory.mktemp('faults') / 'bag')
    script = Bringup('--record', bag, '-p', 'kinematics.publish_rate_hz:=20.0',
                     '-p', 'planner.request_timeout_s:=120.0')
    yield script, bag
    script.kill()


def test_graph_comes_up(observer, graph):
    session, seen = observer
    script, _ = graph
    assert script.wait_nodes(NODES, liveness_s(3.0)) is not None, script.output()
    started = time.monotonic()
    assert _keeps_arriving(session, seen, POSES, started - 60.0, timeout=liveness_s(3.0)), \
        script.output()
    assert _keeps_arriving(session, seen, CONTACTS, started - 60.0, timeout=liveness_s(3.0)), \
        script.output()


@pytest.mark.parametrize('victim', NODES)
def test_kill_9_restarts_the_node_and_the_rest_keeps_working(observer, graph, victim):
    session, seen = observer
    script, bag = graph
    pids = script.wait_nodes(NODES, liveness_s(3.0))
    assert pids is not None, script.output()
    session.spin_for(0.5)
    killed_at = time.monotonic()
    KILL_WALL_TIMES[victim] = time.time()
    observed_before = [stamp for arrival, stamp in seen[POSES] if arrival < killed_at]
    os.kill(pids[victim], signal.SIGKILL)
    FAULTS.append('kill -9 %s' % victim)
    # While it is down the others go on: frames flow unless the publisher itself died.
    if victim != 'kinematics':
        assert _keeps_arriving(session, seen, POSES, killed_at, timeout=liveness_s(0.1)), \
            script.output()
    restarted = script.wait_nodes([victim], liveness_s(3.0), exclude={victim: pids[victim]})
    assert restarted is not None, '%s was not restarted:\n%s' % (victim, script.output()[-4000:])
    assert is_alive(script.popen), script.output()[-4000:]
    back = time.monotonic()
    # Everyone works again: new frames, and contacts for frames published after the restart;
    # a restarted recorder records again (its own report, not the frames seen here).
    for topic in (POSES, CONTACTS):
        assert _keeps_arriving(session, seen, topic, back, timeout=liveness_s(3.0)), \
            script.output()[-4000:]
    if victim == 'recorder':
        assert wait_recorded(session.node, session.executor, POSES, liveness_s(3.0)), \
            script.output()[-4000:]
    # The restarted node stays up (a restart that exits again at once is no restart).
    session.spin_for(2.0)
    survivors = script.node_pids()
    assert survivors.get(victim) == restarted[victim], \
        '%s did not stay up after its restart:\n%s' % (victim, script.output()[-4000:])
    assert is_alive(script.popen), script.output()[-4000:]
    for name in NODES:
        if name != victim:
            assert survivors.get(name) == pids[name], '%s died too' % name
    if victim == 'recorder':
        # What arrived within one flush period before a kill -9 may be lost with it.
        observed_before = [stamp for arrival, stamp in seen[POSES]
                           if arrival < killed_at - RECORDER_FLUSH_S - 0.5]
    BEFORE_KILL[victim] = observed_before


def test_sigint_stops_everything_and_the_bag_has_what_came_before_each_kill(observer, graph):
    session, seen = observer
    script, bag = graph
    pids = script.node_pids()
    code, seconds = script.interrupt(timeout=STOP_BOUND_S)
    FAULTS.append('SIGINT to dragon_bringup')
    record_figure('faults: graph down after SIGINT (s)', '%.2f' % seconds)
    assert code == 0, script.output()[-4000:]
    assert seconds < STOP_BOUND_S
    assert not [p for p in pids.values() if os.path.exists('/proc/%d' % p)]
    # The bag, and any bag a restarted recorder continued into next to it: all readable.
    parent, name = os.path.split(bag)
    bags = [bag] + sorted(os.path.join(parent, d) for d in os.listdir(parent)
                          if d.startswith(name + '_'))
    bag_stamps = set()
    for path in bags:
        messages = read_bag(path)
        bag_stamps |= {header_stamp(raw) for _, raw in messages.get(POSES, [])}
    record_figure('faults: bags after the run', len(bags))
    assert bag_stamps, 'no handle_poses in the bag'
    first = min(bag_stamps)
    lost = {}
    for victim, before in BEFORE_KILL.items():
        window = [s for s in before if s >= first]
        lost[victim] = len([s for s in window if s not in bag_stamps])
        record_figure('faults: handle_poses before kill -9 %s' % victim,
                      'observer %d, of them in the bag %d'
                      % (len(window), len(window) - lost[victim]))
    missing = sorted(s[0] + 1e-9 * s[1] for before in BEFORE_KILL.values() for s in before
                     if s >= first and s not in bag_stamps)
    where = ['%s at %.2f s' % (victim, wall - missing[0]) for victim, wall in
             KILL_WALL_TIMES.items()] if missing else []
    assert not any(lost.values()), (
        'lost before each kill: %s; %d missing stamps span %.2f s; kills after the first '
        'missing stamp: %s' % (lost, len(set(missing)), missing[-1] - missing[0] if missing
                               else 0.0, ', '.join(where)))


def test_sigint_during_a_long_ga_request_stops_everything_within_5_s(observer):
    from dragon_msgs.srv import PlanTurnaround
    session, _ = observer
    script = Bringup('-p', 'planner.request_timeout_s:=600.0', '--quiet')
    try:
        pids = script.wait_nodes(('kinematics', 'collision', 'planner'), liveness_s(3.0))
        assert pids is not None, script.output()
        client = session.node.create_client(PlanTurnaround, '/dragon/planner/plan_turnaround')
        deadline = time.monotonic() + liveness_s(3.0)
        while not client.wait_for_service(timeout_sec=0.2):
            assert is_alive(script.popen) and time.monotonic() < deadline, \
                'no plan_turnaround service:\n' + script.output()[-4000:]
        # Valid but expensive: minutes of GA at the least. Three arcs: a feasible two-arc
        # design is optimal in closed form and answered without the GA (how fast depends on
        # the machine, so the test would too).
        future = client.call_async(PlanTurnaround.Request(
            radius_ratios=[2.0, 1.5], population=500, generations=100000, seed=7))
        session.spin_for(2.0)
        assert not future.done(), 'the long GA request finished early: %r' % future.result()
        code, seconds = script.interrupt(timeout=STOP_BOUND_S)
        FAULTS.append('SIGINT to dragon_bringup during a GA request')
        record_figure('faults: graph down after SIGINT during a GA request (s)',
                      '%.2f' % seconds)
        assert code == 0, script.output()[-4000:]
        assert seconds < STOP_BOUND_S, script.output()[-4000:]
        assert not [p for p in pids.values() if os.path.exists('/proc/%d' % p)]
        client.remove_pending_request(future)
        session.node.destroy_client(client)
    finally:
        script.kill()


def test_kill_9_of_the_start_script_leaves_no_orphans_and_a_readable_bag(observer, tmp_path):
    session, seen = observer
    bag = str(tmp_path / 'bag')
    script = Bringup('--record', bag, '--quiet')
    try:
        pids = script.wait_nodes(NODES, liveness_s(3.0))
        assert pids is not None, script.output()
        since = time.monotonic()
        assert _keeps_arriving(session, seen, POSES, since, timeout=liveness_s(3.0)), \
            script.output()
        # Frames the recorder reports written, then past its next flush (1 s period): they must
        # survive its supervisor's death.
        assert wait_recorded(session.node, session.executor, POSES, liveness_s(3.0)), \
            script.output()
        session.spin_for(1.5)
        os.kill(script.pid, signal.SIGKILL)
        FAULTS.append('kill -9 dragon_bringup')
        # The nodes get SIGTERM from the kernel when their supervisor dies (PR_SET_DEATHSIG).
        gone = wait_for(lambda: not [p for p in pids.values() if os.path.exists('/proc/%d' % p)
                                     and _state(p) != 'Z'], liveness_s(0.1))
        assert gone, 'orphans left: %s' % {n: p for n, p in pids.items()
                                           if os.path.exists('/proc/%d' % p)}
        messages = read_bag(bag)
        assert messages.get(POSES), 'the recorder closed an empty bag'
    finally:
        script.kill()


def _state(pid):
    """Return the one-letter state of a process from /proc/<pid>/stat ('' if it is gone)."""
    try:
        with open('/proc/%d/stat' % pid) as stream:
            return stream.read().rsplit(')', 1)[1].split()[0]
    except (OSError, IndexError):
        return ''


def test_a_full_disk_ends_the_recording_readable_and_the_graph_plays_its_whole_duration(
        observer, small_disk):
    """
    F7: the recorder on a 2 MB disk stops at the full disk with an ERROR, not a crash.

    Before: two chained tracebacks, a bag no reader opened, two restarts onto the full disk (an
    empty bag_2), and the start script gave up on the graph (exit 1 after 13 s).
    """
    from diagnostic_msgs.msg import DiagnosticArray
    session, seen = observer
    bag = str(small_disk / 'bag')
    errors = []

    def on_array(array):
        errors.extend(s.message for s in array.status
                      if s.name == 'recorder: bag' and s.level == b'\x02')
    subscription = session.node.create_subscription(DiagnosticArray, '/diagnostics', on_array,
                                                    10)
    # Frames of 33 kB at 50 Hz fill 2 MB in about 1.3 s of playback (3 Hz would do in 20 s).
    duration = 20.0
    script = Bringup('--record', bag, '--duration', '%g' % duration, '--no-planner', '--quiet',
                     '-p', 'kinematics.publish_rate_hz:=50.0')
    FAULTS.append('full disk under the recorder')
    try:
        assert wait_for(lambda: errors or script.popen.poll() is not None, liveness_s(3.0),
                        session.executor), script.output()
        ended_at = time.monotonic()
        assert errors and 'recording stopped: the disk of %s is full' % bag in errors[0], \
            (errors, script.output()[-4000:])
        # The others play on after it: frames and contacts keep coming, from the same nodes.
        for topic in (POSES, CONTACTS):
            assert _keeps_arriving(session, seen, topic, ended_at + 0.5), script.output()[-4000:]
        code = script.popen.wait(duration + liveness_s(3.0))
        out = script.output()
        starts = {name: len(script.pids(name)) for name in ('kinematics', 'collision', 'recorder')}
    finally:
        session.node.destroy_subscription(subscription)
        script.kill()
    assert code == 3, out   # ran its course; a node ended for good on the way
    assert 'duration of %g s reached' % duration in out and 'Traceback' not in out, out
    assert 'recorder ENDED: exited with code 3' in out and 'free of' in out, out
    # Started once each: the recorder never restarted onto the full disk, the others never died.
    assert starts == {'kinematics': 1, 'collision': 1, 'recorder': 1}, out
    for name in ('kinematics', 'collision'):
        assert '%s stopped (exit code 0)' % name in out, out
    # Every bag left opens in rosbags, each message decoded from the bag's own definitions.
    bags = sorted(small_disk.iterdir())
    assert [p.name for p in bags] == ['bag'], bags
    counts = bag_readers.rosbags_counts(bags[0])
    assert counts[POSES] > 0, counts
    assert bag_readers.mcap_ros2_counts(bags[0]) == counts
    record_figure('faults: full disk: messages in the bag', sum(counts.values()))
