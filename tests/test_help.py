"""
Help everywhere: every executable and script prints its usage on --help and -h, starts nothing.

Each installed executable (every file under install/<package>/lib/<package>/) and each script
the README names runs with ``--help`` and ``-h`` in an empty folder, in a session of its own,
with a ROS_DOMAIN_ID no DDS can use: it must exit 0 with its usage on stdout, write no file,
leave no process, and, being unable to start anything of ROS there, prove it tried none (a
node would exit 2 on that domain). A node's help also runs in this run's own domain under a
graph observer: no node appears. ``make help`` lists every target with a line each. The main
job's viewer, when 8765 is held by a listener this test opens (in a network namespace of its
own where it can make one), listens elsewhere and says where.
"""

import os
from pathlib import Path
import re
import signal
import socket
import subprocess
import sys
import time

from graph_helpers import executable, wait_for
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = [str(ROOT / 'scripts' / 'ros2_run'), str(ROOT / 'scripts' / 'ros_env.sh')]
NODES = {'kinematics_node': 'kinematics', 'collision_node': 'collision',
         'planner_node': 'planner', 'recorder_node': 'recorder', 'viewer_node': 'viewer'}
UNUSABLE_DOMAIN = '300'   # above every DDS's limit: rcl cannot make a participant on it


def installed():
    """(package, executable) of every executable under this workspace's install/."""
    return sorted((p.parent.name, p.name) for p in (ROOT / 'install').glob('*/lib/*/*')
                  if p.is_file() and os.access(p, os.X_OK))


def run_help(argv, folder, domain=UNUSABLE_DOMAIN):
    """Run ``argv`` in ``folder`` in its own session; return (code, stdout, stderr)."""
    env = dict(os.environ, ROS_DOMAIN_ID=domain)
    proc = subprocess.Popen(argv, cwd=folder, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=liveness_s(0.5))
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    try:   # a process left in the session (a node started in the background) is a failure
        os.killpg(proc.pid, 0)
        left = True
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        left = False
    assert not left, '%s left a process running' % argv
    return proc.returncode, out, err


def test_every_installed_executable_is_listed():
    names = {name for _, name in installed()}
    assert set(NODES) | {'dragon_bringup', 'dragon_main_job', 'dragon_answer'} <= names


@pytest.mark.parametrize('package,name', installed())
@pytest.mark.parametrize('flag', ['--help', '-h'])
def test_each_executable_prints_its_usage_and_starts_nothing(tmp_path, package, name, flag):
    code, out, err = run_help([SCRIPTS[0], package, name, flag], tmp_path)
    assert code == 0, (code, out, err)
    assert out.startswith('usage:') and name in out.splitlines()[0], out[:300]
    assert list(tmp_path.iterdir()) == [], 'files written: %s' % list(tmp_path.iterdir())
    if name in NODES:
        assert 'Node: %s ' % NODES[name] in out
        assert re.search(r'\(double, default [^)]*in \[', out), 'no range'
        assert '--ros-args' in out and 'Topics, services and actions:' in out
        assert re.search(r'^  (publishes|subscribes|serves) ', out, re.M), out


def test_a_nodes_help_creates_no_node_in_the_graph(tmp_path, ros_node):
    node, executor = ros_node
    namespace = '/help_probe'
    seen = []
    proc = subprocess.Popen([SCRIPTS[0], 'dragon_kinematics', 'kinematics_node', '--help',
                             '--ros-args', '-r', '__ns:=' + namespace], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def watch():
        seen.extend(n for n in node.get_node_names_and_namespaces() if n[1] == namespace)
        return proc.poll() is not None
    assert wait_for(watch, liveness_s(0.5), executor)
    assert proc.returncode == 0 and proc.stdout.read().startswith('usage:')
    wait_for(lambda: watch() and False, 2.0, executor)   # discovery of a late participant
    assert seen == [], seen


@pytest.mark.parametrize('script', SCRIPTS, ids=['ros2_run', 'ros_env.sh'])
@pytest.mark.parametrize('flag', ['--help', '-h'])
def test_each_script_prints_its_usage(tmp_path, script, flag):
    code, out, err = run_help([script, flag], tmp_path)
    assert code == 0 and out.startswith('usage: scripts/'), (code, out, err)
    assert list(tmp_path.iterdir()) == []


def test_make_help_lists_every_target_with_a_line():
    done = subprocess.run(['make', '--no-print-directory', '-C', str(ROOT), 'help'],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    lines = {m.group(1): m.group(2) for m in re.finditer(r'^  (\S+)\s+(\S.*)$', done.stdout,
                                                         re.M)}
    phony = re.search(r'^\.PHONY:(.*)$', (ROOT / 'Makefile').read_text(), re.M).group(1)
    assert set(phony.split()) == set(lines), (phony, lines)
    for target in ('run', 'test', 'bench'):
        assert len(lines[target]) > 10, lines


def test_a_port_held_by_a_listener_is_not_chosen():
    from dragon_viewer.ports import free_or_any, is_free
    with socket.socket() as held:
        held.bind(('127.0.0.1', 0))
        held.listen()
        port = held.getsockname()[1]
        assert not is_free(port)
        assert free_or_any((port, 0)) == ((0, 0), [port])
    assert is_free(port)


HOLD_AND_RUN = """
import os, socket, sys
held = socket.socket()
try:
    held.bind(('127.0.0.1', 8765))
    held.listen()
    os.set_inheritable(held.fileno(), True)   # held by the job itself from here on
    print('held 8765', flush=True)
except OSError as error:
    print('8765 already taken: %s' % error, flush=True)
os.execv(sys.argv[1], sys.argv[1:])
"""


def _own_network():
    prefix = ['unshare', '--net', 'sh', '-c', 'ip link set lo up && exec "$@"', 'netns']
    try:
        ok = subprocess.run(prefix + ['true'], capture_output=True, timeout=30).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        ok = False
    return prefix if ok else []


def test_the_main_job_takes_free_viewer_ports_when_8765_is_held(tmp_path):
    """What ``make run`` runs: dragon_main_job without --view-ports; 8765 held by a listener."""
    argv = _own_network() + [sys.executable, '-c', HOLD_AND_RUN,
                             executable('dragon_bringup', 'dragon_main_job'), '--quick',
                             '--duration', '60', '--out', str(tmp_path)]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    lines, started = [], time.monotonic()
    try:
        for line in proc.stdout:
            lines.append(line.rstrip('\n'))
            if 'watch it live' in line or time.monotonic() - started > liveness_s(1.5):
                break
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
        rest, _ = proc.communicate(timeout=liveness_s(0.3))
    text = '\n'.join(lines + rest.splitlines())
    print(text)
    assert 'held 8765' in text or '8765 already taken' in text, text
    said = [ln for ln in lines if 'viewer: port 8765' in ln]
    assert said and 'taken' in said[0] and '--view-ports' in said[0], text[-3000:]
    live = [ln for ln in lines if 'watch it live' in ln]
    assert live, text[-3000:]
    foxglove = re.search(r'ws://127\.0\.0\.1:(\d+)', live[0])
    assert foxglove and foxglove.group(1) != '8765', live[0]
    assert re.search(r'page http://127\.0\.0\.1:\d+/', live[0]), live[0]
