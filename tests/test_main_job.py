"""
The main job end to end: the installed ``dragon_main_job`` on a short configuration.

One run (``--quick --duration 5``) into a temporary folder: the graph comes up, plays the coil-in
to its limit, the planner answers, the bag is closed and read back, the report is written. The
bag is read here again with a typestore built ONLY from the bag's own message definitions
(rosbags, no ROS), so every message must deserialize from what the bag itself carries.
"""

import math
import os
import signal
import socket
import subprocess
import time

from graph_helpers import executable
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

# Liveness bound of a whole --quick job (~25 s on the README's machine): 24x that, about 5x a
# machine 5x slower (20x of that would exceed the per-test bound of pytest.ini).
RUN_TIMEOUT_S = 600.0


@pytest.fixture(scope='module')
def job(tmp_path_factory):
    out = tmp_path_factory.mktemp('runs')
    proc = subprocess.run(
        [executable('dragon_bringup', 'dragon_main_job'), '--quick', '--duration', '5',
         '--view-ports', '0', '0', '--out', str(out)], capture_output=True, text=True,
        timeout=RUN_TIMEOUT_S,
        env=os.environ.copy())
    runs = [p for p in out.iterdir() if p.is_dir()]
    return proc, out, runs


def test_exit_code_and_last_line_names_the_folder(job):
    proc, out, runs = job
    assert len(runs) == 1, 'expected one run folder, got %s' % runs
    lines = proc.stdout.strip().splitlines()
    assert lines and lines[-1] == 'run folder: %s' % runs[0].resolve(), proc.stdout[-2000:]
    assert proc.returncode == 0, 'exit %d\n%s\n%s' % (
        proc.returncode, proc.stdout[-4000:], proc.stderr[-2000:])


def test_folder_holds_every_artifact(job):
    _, _, runs = job
    run = runs[0]
    for name in ('result1.xlsx', 'result1_位置.csv', 'result1_速度.csv', 'result2.xlsx',
                 'result2.csv', 'result4.xlsx', 'result4_位置.csv', 'result4_速度.csv',
                 'summary.md', 'job_params.yaml', 'bag/metadata.yaml'):
        assert (run / name).is_file(), name
    for node in ('kinematics', 'collision', 'planner', 'recorder'):
        assert (run / 'logs' / (node + '.log')).is_file(), node
    pngs = {p.name for p in (run / 'figures').glob('*.png')}
    assert {'dragon_coil_in.png', 'coil_in_limit.png', 'speeds_coil_in.png',
            'speeds_turnaround.png', 'pitch_search.png', 'ga_convergence.png',
            'turnaround_path.png'} <= pngs
    text = (run / 'summary.md').read_text(encoding='utf-8')
    assert '## The ROS graph' in text and '### Bag `bag`' in text
    for service in ('coil_in_limit', 'search_pitch', 'plan_turnaround', 'max_head_speed'):
        assert '| %s | success = True' % service in text, service


def _job_t_end(run):
    for line in (run / 'job_params.yaml').read_text().splitlines():
        if line.strip().startswith('t_end:'):
            return float(line.split(':', 1)[1])
    raise AssertionError('no t_end in job_params.yaml')


def test_bag_reads_back_completely_from_its_own_definitions(job):
    from dragon_recorder.service_events import types_from_msgdef
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_typestore, Stores
    _, _, runs = job
    run = runs[0]
    typestore = get_typestore(Stores.EMPTY)
    counts, times, events = {}, [], {}
    with Reader(run / 'bag') as reader:
        types = {}
        for conn in reader.connections:
            # get_types_from_msg, with the generated service types kept under pkg/srv/.
            types.update(types_from_msgdef(conn.msgdef.data, conn.msgtype))
        typestore.register(types)
        path_times = []   # the frames played on the job's own path, after its nav_msgs/Path
        routes = []       # what the kinematics says it played: the same path, once
        for conn, _, raw in reader.messages():
            msg = typestore.deserialize_cdr(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == '/dragon/kinematics/route':
                routes.append(msg)
            elif conn.msgtype == 'nav_msgs/msg/Path':
                assert not path_times and len(msg.poses) > 100
                played_on, path = path_times, msg
            elif conn.msgtype == 'dragon_msgs/msg/DragonState':
                assert len(msg.handles) == len(msg.speeds) == 224
                (path_times if counts.get('/dragon/path') else times).append(msg.scenario_time)
            elif conn.msgtype == 'geometry_msgs/msg/PoseArray':
                assert len(msg.poses) == 224
            elif conn.topic.endswith('/_service_event'):
                events.setdefault(conn.topic, []).append(msg.info.event_type)
        assert sum(counts.values()) == reader.message_count
    for topic in ('/dragon/handle_poses', '/dragon/dragon_state', '/dragon/contacts'):
        assert counts.get(topic, 0) > 10, counts
    # Playback from t = 0 (after the frozen t = 0 frames) to the coil-in limit, in order.
    assert times[0] == 0.0
    assert all(b >= a for a, b in zip(times, times[1:]))
    assert math.isclose(times[-1], _job_t_end(run), abs_tol=1e-9)
    # Then the path, from its first point (t = 0) to its last (its length at 1 m/s), in order.
    xy = [(p.pose.position.x, p.pose.position.y) for p in path.poses]
    assert len(routes) == 1 and len(routes[0].poses) == len(xy), len(routes)
    assert max(math.dist(a, (p.pose.position.x, p.pose.position.y))
               for a, p in zip(xy, routes[0].poses)) < 1e-9
    length = math.fsum(math.dist(a, b) for a, b in zip(xy, xy[1:]))
    assert played_on is path_times and path_times[0] < 0.1 * length
    assert all(b >= a for a, b in zip(path_times, path_times[1:]))
    assert math.isclose(path_times[-1], length, abs_tol=1e-9)
    # The summary's counts are the bag's.
    text = (run / 'summary.md').read_text(encoding='utf-8')
    for topic, n in counts.items():
        assert '| %s | ' % topic in text and ' | %d |' % n in text
    # Each planner service answered one call: request received (1), response sent (2); the
    # summary lists it from the bag with its duration.
    for service in ('coil_in_limit', 'search_pitch', 'plan_turnaround', 'max_head_speed'):
        name = '/dragon/planner/' + service
        assert events.get(name + '/_service_event') == [1, 2], events
        rows = [ln for ln in text.splitlines() if ln.startswith('| %s | ' % name)]
        assert len(rows) == 1 and rows[0].split(' | ')[3] == 'True', rows
        assert float(rows[0].split(' | ')[2]) > 0.0


@pytest.mark.parametrize('args, named', [(('--duration', '-1'), 'duration'),
                                         (('--view-ports', '99999', '1'), 'view-ports')])
def test_bad_arguments_exit_2(args, named):
    proc = subprocess.run([executable('dragon_bringup', 'dragon_main_job'), *args],
                          capture_output=True, text=True, timeout=liveness_s(0.3))
    assert proc.returncode == 2
    assert named in proc.stderr and 'usage: dragon_main_job' in proc.stderr


def test_an_out_folder_that_cannot_be_made_is_refused(tmp_path):
    (tmp_path / 'a_file').write_text('mine')
    proc = subprocess.run([executable('dragon_bringup', 'dragon_main_job'), '--no-graph',
                           '--quick', '--out', str(tmp_path / 'a_file')],
                          capture_output=True, text=True, timeout=liveness_s(0.3))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert 'cannot make a run folder in' in proc.stderr and 'Traceback' not in proc.stderr
    assert (tmp_path / 'a_file').read_text() == 'mine'


def _children_of_run(run_dir):
    """Pids of live processes whose command line names ``run_dir`` (the job's nodes)."""
    pids = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open('/proc/%s/cmdline' % entry, 'rb') as stream:
                cmdline = stream.read().decode(errors='replace')
            with open('/proc/%s/stat' % entry) as stream:
                state = stream.read().rsplit(')', 1)[1].split()[0]
        except OSError:
            continue
        if str(run_dir) in cmdline and '--ros-args' in cmdline and state != 'Z':
            pids.append(int(entry))
    return pids


def test_sigint_brings_the_graph_down(tmp_path, taken):
    """
    SIGINT during playback: exit 130 within the stop budget, no node left, folder named.

    The viewer is given a port held by this test: a viewer that cannot start is said before
    the playback, and the job plays on.
    """
    proc = subprocess.Popen(
        [executable('dragon_bringup', 'dragon_main_job'), '--quick', '--duration', '60',
         '--view-ports', str(taken.getsockname()[1]), '0', '--out', str(tmp_path)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=os.environ.copy())
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line.rstrip('\n'))
            if 'kinematics plays' in line:
                break
        # The viewer's port is held here: the job says so and goes on without it.
        said = [ln for ln in lines if 'the viewer is not running' in ln]
        assert said and 'Address already in use' in said[0], '\n'.join(lines)
        run = next(p for p in tmp_path.iterdir() if p.is_dir())
        assert _children_of_run(run), 'no node of the run is running:\n' + '\n'.join(lines)
        started = time.monotonic()
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=liveness_s(0.3))
        seconds = time.monotonic() - started
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    lines += rest.strip().splitlines()
    assert proc.returncode == 130, '\n'.join(lines[-20:])
    assert seconds < liveness_s(0.25)
    assert lines[-1] == 'run folder: %s' % run.resolve()
    assert _children_of_run(run) == []


@pytest.fixture
def taken():
    """Hold a loopback TCP port (listening) for the test: no server can bind it."""
    with socket.socket() as held:
        held.bind(('127.0.0.1', 0))
        held.listen()
        yield held


def test_animations_are_written_and_linked(job):
    from PIL import Image
    proc, _, runs = job
    run = runs[0]
    text = (run / 'summary.md').read_text(encoding='utf-8')
    for name in ('coil_in.gif', 'turnaround.gif'):
        path = run / 'figures' / name
        assert path.is_file(), proc.stdout[-3000:]
        assert 0 < path.stat().st_size <= 10 * 1024 * 1024
        assert Image.open(path).n_frames > 10
        assert '](figures/%s)' % name in text, name
        assert '%s: frame' % name in proc.stdout   # progress while encoding


def test_an_empty_discovery_range_reaches_the_job_nodes_as_localhost(tmp_path, monkeypatch):
    """The main job's children run with LOCALHOST when the variable is set but EMPTY."""
    from dragon_bringup.job_playback import Children
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', '')
    params = tmp_path / 'job_params.yaml'
    params.write_text('/**/collision:\n  ros__parameters:\n    link_tolerance: 0.001\n')
    children = Children(['collision'], params, tmp_path)
    try:
        pid = children.pid('collision')
        assert pid is not None, children.tail('collision')
        with open('/proc/%d/environ' % pid, 'rb') as stream:
            environ = stream.read().split(b'\0')
        assert b'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in environ
        assert b'ROS_AUTOMATIC_DISCOVERY_RANGE=' not in environ
    finally:
        children.stop()


def test_viewer_addresses_are_printed_while_it_plays(job):
    import re
    proc, _, _ = job
    lines = proc.stdout.splitlines()
    watch = [i for i, ln in enumerate(lines) if re.search(
        r'watch it live: page http://127\.0\.0\.1:\d+/  Foxglove WebSocket '
        r'ws://127\.0\.0\.1:\d+$', ln)]
    done = [i for i, ln in enumerate(lines) if 'playback done' in ln]
    assert watch and done and watch[0] < done[0], proc.stdout[-3000:]
