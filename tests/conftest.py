"""
Fixtures for cross-package and whole-graph tests (see graph_helpers for the process helpers).

Tests never use launch: each test gets its own ``rclpy.Context`` (``ros_context``), every node it
creates passes ``context=`` and is destroyed at teardown, and graph processes are the installed
executables, resolved as ``ros2 run`` resolves them.
"""

import os
import subprocess

from graph_helpers import RosProcess
import pytest


@pytest.fixture(scope='session', autouse=True)
def reliability_figures(tmp_path_factory):
    """Keep this run's reliability figures in a folder of its own (concurrent runs never mix)."""
    import reliability_helpers
    reliability_helpers.FIGURES_DIR = tmp_path_factory.mktemp('reliability')
    yield reliability_helpers.FIGURES_DIR


def pytest_terminal_summary(terminalreporter):
    import reliability_helpers
    folder = reliability_helpers.FIGURES_DIR
    if folder is not None and any(folder.iterdir()):
        terminalreporter.write_line('reliability figures of this run: %s' % folder)


@pytest.fixture
def ros_context():
    """Give one test a fresh rclpy context (shut down afterwards)."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture
def ros_node(ros_context):
    """Give a test node in ``ros_context`` with a single-threaded executor: (node, executor)."""
    from rclpy.executors import SingleThreadedExecutor
    node = __import__('rclpy').create_node('test_observer', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()


@pytest.fixture
def processes():
    """Start installed nodes as child processes; every one is stopped at teardown."""
    started = []

    def start(package, name, *args, **kwargs):
        proc = RosProcess(package, name, *args, **kwargs)
        started.append(proc)
        return proc
    yield start
    for proc in started:
        proc.stop()


@pytest.fixture
def small_disk(tmp_path):
    """
    Give a 2 MB file system of its own (tmpfs, mounted here: root), unmounted at teardown.

    Skips with the reason when this machine does not let the test mount one.
    """
    where = tmp_path / 'small_disk'
    where.mkdir()
    done = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=2m', 'tmpfs', str(where)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip('cannot mount a 2 MB tmpfs for a full disk here (needs root): %s'
                    % (done.stderr.strip() or 'mount exited %d' % done.returncode))
    try:
        yield where
    finally:
        subprocess.run(['umount', '-l', str(where)], capture_output=True)
