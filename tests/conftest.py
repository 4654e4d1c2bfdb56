"""
Fixtures for cross-package and whole-graph tests (see graph_helpers for the process helpers).

Tests never use launch: each test gets its own ``rclpy.Context`` (``ros_context``), every node it
creates passes ``context=`` and is destroyed at teardown, and graph processes are the installed
executables, resolved as ``ros2 run`` resolves them.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from graph_helpers import RosProcess  # noqa: E402, I100
import pytest  # noqa: E402, I100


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
