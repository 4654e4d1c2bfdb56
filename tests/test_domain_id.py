"""
A ROS_DOMAIN_ID that DDS cannot use, tried as a stranger would: every executable refuses it.

Before, ``ROS_DOMAIN_ID=300`` ended each node, the start script and the main job inside node
creation with exit code 1 and only Fast DDS's log line ("Calculated port number is too high"),
and ``ROS_DOMAIN_ID=-1`` ran silently in domain 0. Now each says which value, why and what to
use, before joining any graph. The reference for the limit is the DDSI-RTPS port mapping
(``test_domain_id_limit`` in src/dragon_ros/test), not the code's constant.
"""

import os
import subprocess
import sys

from graph_helpers import Bringup, executable, RosProcess
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

# '7x' and '-1' ran silently before (rcl read them as domain 7 and as its default, 0), and so
# did '010', '0213' and '1_0': the project's check read them as 10, 213 and 10, rcl (strtoul,
# base 0) as 8, 139 and 1.
BAD = {'300': 'DDS has no ports for a domain above 232', '-1': 'is negative',
       '7x': 'is not an integer', '010': 'has a leading zero', '0213': 'has a leading zero',
       '1_0': 'is not an integer'}
#: What rcl reads each of them as (strtoul base 0; rclpy's Context.get_domain_id() here).
RCL_READS = {'010': 8, '0213': 139, '1_0': 1, '7x': 7, '-1': 0}


def _env(value):
    env = os.environ.copy()
    env['ROS_DOMAIN_ID'] = value
    return env


@pytest.mark.parametrize('value', sorted(BAD))
def test_a_node_refuses_the_domain_with_the_reason(value):
    proc = RosProcess('dragon_kinematics', 'kinematics_node', env=_env(value))
    try:
        code = proc.popen.wait(liveness_s(0.3))
    finally:   # a node that takes the domain runs on: never leave it behind
        proc.stop()
    out = proc.output()
    assert code == 2, out
    assert 'kinematics: cannot initialise ROS: ROS_DOMAIN_ID=' in out, out
    assert BAD[value] in out and 'use 0..232' in out and 'RTPS' not in out, out
    if value in RCL_READS and value != '-1':
        assert 'rcl would read domain %d' % RCL_READS[value] in out, out


@pytest.mark.parametrize('value', sorted(RCL_READS))
def test_rcl_reads_what_the_refusal_says(value):
    """The domain named in the refusal is rcl's own reading (rclpy, not the project's code)."""
    script = ('import os, rclpy\nc = rclpy.Context()\nrclpy.init(context=c)\n'
              'print(c.get_domain_id())\nrclpy.shutdown(context=c)\n')
    done = subprocess.run([sys.executable, '-c', script], env=_env(value), capture_output=True,
                          text=True, timeout=liveness_s(0.3))
    assert done.returncode == 0, done.stderr
    assert int(done.stdout.split()[-1]) == RCL_READS[value]


def test_the_start_script_refuses_it_before_any_node_starts():
    proc = Bringup('--no-planner', env=_env('300'))
    try:
        code = proc.popen.wait(liveness_s(0.3))
        out = proc.output()
    finally:
        proc.close()
    assert code == 1, out
    assert 'dragon_bringup: cannot start the graph: ROS_DOMAIN_ID=300' in out, out
    assert 'started (pid' not in out and 'RTPS' not in out, out


def test_the_main_job_refuses_it_as_a_usage_error():
    done = subprocess.run([executable('dragon_bringup', 'dragon_main_job'), '--quick'],
                          env=_env('300'), capture_output=True, text=True,
                          timeout=liveness_s(0.3))
    assert done.returncode == 2, done.stderr
    assert 'cannot start the graph: ROS_DOMAIN_ID=300' in done.stderr, done.stderr
    assert 'usage: dragon_main_job' in done.stderr
