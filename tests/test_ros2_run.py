"""
scripts/ros2_run (bash) finds every installed executable where dragon_bringup.processes does.

``dragon_bringup.processes.executable`` asks ament_index_python (the ament index library) for
the package prefix; ``scripts/ros2_run`` searches AMENT_PREFIX_PATH in bash so that a question
starts one Python, not two.  Both must give the same file for every installed executable, the
same message and exit code for a missing package or executable, and the child environment of
``child_env`` (discovery on this machine, unbuffered output).
"""

import json
import os
from pathlib import Path
import subprocess
import sys

from dragon_bringup.processes import child_env, executable
import pytest

ROOT = Path(__file__).resolve().parents[1]
ROS2_RUN = str(ROOT / 'scripts' / 'ros2_run')


def installed_executables():
    """(package, name) of every file under <prefix>/lib/<package>/ of the indexed packages."""
    found = []
    for prefix in os.environ['AMENT_PREFIX_PATH'].split(os.pathsep):
        index = Path(prefix, 'share', 'ament_index', 'resource_index', 'packages')
        for package in sorted(p.name for p in index.glob('*')) if index.is_dir() else ():
            lib = Path(prefix, 'lib', package)
            found += [(package, f.name) for f in sorted(lib.glob('*'))
                      if f.is_file() and os.access(f, os.X_OK)]
    return sorted(set(found))


def ros2_run(*args, env=None):
    return subprocess.run([ROS2_RUN, *args], capture_output=True, text=True, timeout=60,
                          env=env, stdin=subprocess.DEVNULL)


def test_every_installed_executable_resolves_to_the_same_file():
    pairs = installed_executables()
    assert ('dragon_report', 'dragon_answer') in pairs and len(pairs) >= 8, pairs
    for package, name in pairs:
        done = ros2_run('--prefix', 'echo', package, name, 'an argument')
        assert done.returncode == 0, done.stderr
        assert done.stdout == executable(package, name) + ' an argument\n', (package, name)


@pytest.mark.parametrize('package,name', [('no_such_package', 'x'),
                                          ('dragon_report', 'no_such_executable'),
                                          ('dragon_report/../dragon_report', 'dragon_answer'),
                                          ('', 'dragon_answer')])
def test_a_missing_executable_gets_the_same_error_both_ways(package, name):
    ours = ros2_run(package, name)
    python = subprocess.run([sys.executable, '-m', 'dragon_bringup.processes', package, name],
                            capture_output=True, text=True, timeout=60)
    assert (ours.returncode, ours.stderr) == (python.returncode, python.stderr)
    assert ours.returncode == 2 and 'make setup' in ours.stderr and ours.stdout == ''


def test_usage_error_exits_with_2():
    for args in ((), ('dragon_report',), ('--prefix',)):
        done = ros2_run(*args)
        assert done.returncode == 2 and done.stderr.startswith('usage:'), (args, done)


@pytest.mark.parametrize('start', [{'ROS_AUTOMATIC_DISCOVERY_RANGE': ''},
                                   {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                                    'PYTHONUNBUFFERED': ''}])
def test_the_child_gets_child_env(tmp_path, start):
    dump = tmp_path / 'dump_env'
    dump.write_text('#!%s\nimport json, os, sys\nprint(json.dumps(dict(os.environ)))\n'
                    % sys.executable)
    dump.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONUNBUFFERED'}
    env.update(start)
    done = ros2_run('--prefix', str(dump), 'dragon_report', 'dragon_answer', env=env)
    assert done.returncode == 0, done.stderr
    seen = json.loads(done.stdout)
    wanted = child_env(env)
    for key in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'PYTHONUNBUFFERED'):
        assert seen[key] == wanted[key], key
