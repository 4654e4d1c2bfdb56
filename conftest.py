"""
Test-session set-up shared by every test folder.

Each pytest run reserves its own ROS_DOMAIN_ID through domain_coordinator (held until the run
ends), so parallel runs on one machine never see each other, and keeps DDS discovery on loopback
unless the caller chose a discovery range on purpose, and gives the run a ROS_HOME of its own
(what a node remembers, such as refused paths, never reaches the next run or the user's ~/.ros).
Child processes started by tests inherit all three.
"""

import os
import shutil
import tempfile

_reservation = None
_ros_home = None


def pytest_configure(config):
    global _reservation, _ros_home
    if not os.environ.get('DRAGON_TEST_ROS_HOME'):   # the first process of the run (not a worker)
        _ros_home = tempfile.mkdtemp(prefix='dragon_ros_home_')
        os.environ['DRAGON_TEST_ROS_HOME'] = os.environ['ROS_HOME'] = _ros_home
    # Empty counts as unset (rmw would read it as its default, which multicasts off the
    # machine); the same rule as dragon_bringup.processes.child_env, which needs the wheels.
    if not os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip():
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    try:
        import domain_coordinator
    except ImportError:  # pure-core tests can run without the ROS wheels
        return
    _reservation = domain_coordinator.domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(_reservation.__enter__())


def pytest_unconfigure(config):
    global _reservation, _ros_home
    if _ros_home is not None:
        shutil.rmtree(_ros_home, ignore_errors=True)
        _ros_home = None
    if _reservation is not None:
        _reservation.__exit__(None, None, None)
        _reservation = None


def pytest_report_header(config):
    return 'ROS_DOMAIN_ID={} ROS_AUTOMATIC_DISCOVERY_RANGE={}'.format(
        os.environ.get('ROS_DOMAIN_ID', '(unset)'),
        os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '(unset)'))
