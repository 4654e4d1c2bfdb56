"""
Scenario time as ROS time: the kinematics node's /clock drives a node with use_sim_time.

In this process (one context): the kinematics node with ``publish_clock`` and a follower node
with ``use_sim_time:=true``. The follower's clock and the frames' stamps are checked against the
scenario time, through a time_scale change and a pause (time_scale 0). The speed of the scenario
time is measured against this process's monotonic clock (the node plays on the steady clock,
the same CLOCK_MONOTONIC), bracketed by readings before and after each query, so the check is
exact whatever the machine's load. The pure playback arithmetic is checked by hand-computed cases.
"""

import time

from graph_helpers import wait_for
import pytest

pytestmark = pytest.mark.graph

RATE_HZ = 50.0


def test_playback_counts_played_seconds_through_pause_restart_and_loop():
    from dragon_kinematics.playback import Playback
    p = Playback((-100.0, 100.0), scale=4.0, loop=False, now_s=10.0, held=True)
    assert p.at(50.0) == (-100.0, False, 0.0)          # held: nothing runs
    p.release(50.0)
    assert p.at(60.0) == (-60.0, False, 40.0)          # 4 x 10 s
    p.set_scale(0.0, 60.0)
    assert p.at(1e6) == (-60.0, False, 40.0)           # paused
    p.set_scale(1.0, 1e6)
    assert p.at(1e6 + 160.0) == (100.0, False, 200.0)  # exactly at t_end: not past it
    assert p.at(1e6 + 161.0) == (100.0, True, 200.0)   # past it: both stop
    p.restart((0.0, 10.0), 2e6)
    assert p.at(2e6 + 3.0) == (3.0, False, 203.0)      # played never goes back
    p.loop = True
    assert p.at(2e6 + 25.0) == (5.0, False, 225.0)     # 25 s into a 10 s loop


def _scale_bounds(node, executor, seconds=0.5):
    """Bracket the node's scenario-time speed between two queries ``seconds`` apart."""
    a1 = time.monotonic()
    t1 = node.scenario_time()[0]
    b1 = time.monotonic()
    wait_for(lambda: time.monotonic() - b1 >= seconds, 10.0, executor)
    a2 = time.monotonic()
    t2 = node.scenario_time()[0]
    b2 = time.monotonic()
    return (t2 - t1) / (b2 - a1), (t2 - t1) / (a2 - b1), t2


def test_follower_clock_follows_the_scenario_time(ros_node):
    from dragon_kinematics.kinematics_node import KinematicsNode
    from dragon_msgs.msg import DragonState
    from rclpy.parameter import Parameter
    import rclpy
    node, executor = ros_node
    kinematics = KinematicsNode(context=node.context, parameter_overrides=[
        Parameter('publish_clock', value=True), Parameter('use_sim_time', value=True),
        Parameter('publish_rate_hz', value=RATE_HZ), Parameter('time_scale', value=10.0),
        Parameter('discovery_hold_s', value=0.0)])
    follower = rclpy.create_node('follower', context=node.context, parameter_overrides=[
        Parameter('use_sim_time', value=True)])
    for n in (kinematics, follower):
        executor.add_node(n)
    frames = []

    def on_state(msg):
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        frames.append((msg.scenario_time, stamp, follower.get_clock().now().nanoseconds * 1e-9))
    follower.create_subscription(DragonState, '/dragon_state', on_state, 100)
    try:
        # The node that publishes /clock refused to follow it, at start and at runtime.
        assert kinematics.get_parameter('use_sim_time').value is False
        assert not kinematics.set_parameters([Parameter('use_sim_time', value=True)])[0].successful
        for scale in (10.0, 0.0, 2.0):
            if scale != 10.0:
                before = len(frames)
                assert kinematics.set_parameters([Parameter('time_scale', value=scale)])[
                    0].successful
                last = frames[-1][0]
                assert wait_for(lambda: len(frames) >= before + 5, 30.0, executor)
                # No restart: the scenario time goes on from where it was (it is well past 0).
                assert last > 1.0 and all(t >= last for t, _, _ in frames[before:])
            else:
                assert wait_for(lambda: len(frames) >= 10, 30.0, executor)
            low, high, now = _scale_bounds(kinematics, executor)
            assert low * (1 - 1e-9) <= scale <= high * (1 + 1e-9) + 1e-12, (low, high, scale)
            # Coil-in starts at t = 0 and never restarted: /clock, the stamps and the scenario
            # time are one number; the follower's clock is the latest /clock value it got.
            stamps = {round(stamp, 9) for _, stamp, _ in frames}
            for t, stamp, seen in frames:
                assert stamp == pytest.approx(t, abs=2e-9)
                # A /clock value is a frame's time (a later frame may still be queued).
                assert seen == 0.0 or round(seen, 9) in stamps or seen > max(stamps)
            assert [seen for _, _, seen in frames] == sorted(seen for _, _, seen in frames)
            follower_now = follower.get_clock().now().nanoseconds * 1e-9
            if scale == 0.0:
                assert follower_now == pytest.approx(now, abs=2e-9)  # paused: exactly the same
            else:
                assert frames[-5][0] < follower_now <= now + 1e-9
    finally:
        for n in (follower, kinematics):
            executor.remove_node(n)
            n.destroy_node()


def test_bringup_sim_time_puts_the_graph_on_the_scenario_clock(ros_node):
    """``dragon_bringup --sim-time``: kinematics publishes /clock, collision follows it."""
    from dragon_msgs.msg import ContactArray
    from graph_helpers import Bringup, wait_for_node
    from rclpy.parameter_client import AsyncParameterClient
    node, executor = ros_node
    proc = Bringup('--sim-time', '--no-planner', '--time-scale', '5', '--duration', '60')
    try:
        contacts = []
        node.create_subscription(ContactArray, '/dragon/contacts', contacts.append, 10)
        assert wait_for_node(node, 'collision', timeout=30.0, executor=executor), proc.output()
        assert wait_for(lambda: len(contacts) >= 5, 60.0, executor), proc.output()
        values = {}
        for name, keys in (('kinematics', ['publish_clock', 'use_sim_time']),
                           ('collision', ['use_sim_time'])):
            client = AsyncParameterClient(node, '/dragon/' + name)
            assert client.wait_for_services(30.0)
            future = client.get_parameters(keys)
            executor.spin_until_future_complete(future, timeout_sec=30.0)
            values[name] = [v.bool_value for v in future.result().values]
        assert values == {'kinematics': [True, False], 'collision': [True]}
        # Contacts carry the poses' stamps: scenario seconds played (coil-in from t = 0 at x5,
        # well under a minute here), not the system clock's seconds since 1970.
        stamp = contacts[-1].header.stamp
        assert 0.0 < stamp.sec + stamp.nanosec * 1e-9 < 3600.0
        assert contacts[-1].scenario_time == pytest.approx(stamp.sec + stamp.nanosec * 1e-9,
                                                           abs=2e-9)
        code, _ = proc.interrupt(timeout=10.0)
        assert code == 0, proc.output()
    finally:
        proc.close()
