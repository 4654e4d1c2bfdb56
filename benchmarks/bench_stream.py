"""
Stream benchmark: the kinematics node's rate with a reader on every topic, from another process.

Starts the installed kinematics node as a process (through the tests' process helper) at each
requested ``publish_rate_hz`` and subscribes from this process, raw (no deserialization here), to
``handle_poses``, ``dragon_state`` and ``~/markers``. Reports, per topic, the messages received
per second and the p99 of the gaps between arrivals. Targets: at 200 Hz requested, handle_poses
and dragon_state received at >= ``TARGET_SHARE`` (95 %) of the rate, the markers at their
10 Hz; asked for more (400 Hz), the node sustains at least ``SUSTAINED_HZ`` (200 Hz) of
handle_poses and dragon_state. Exit status 1 when a target is missed.
Run: scripts/ros_env.sh python benchmarks/bench_stream.py [--seconds 8] [--rates 200 400]
"""

import argparse
import os
import sys
import time

from dragon_bringup.processes import keep_discovery_local
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'tests'))
keep_discovery_local()  # this process observes the nodes with their discovery range

from graph_helpers import RosProcess  # noqa: E402, I100

NAMESPACE = '/bench_stream'
JUDGED_RATE_HZ = 200.0
TARGET_SHARE = 0.95
SUSTAINED_HZ = 200.0
MARKER_RATE_HZ = 10.0


def measure(context, rate_hz, seconds):
    """Start the node at ``rate_hz``, receive for ``seconds``: {topic: arrival times (s)}."""
    from dragon_msgs.msg import DragonState
    from geometry_msgs.msg import PoseArray
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from visualization_msgs.msg import MarkerArray
    node = rclpy.create_node('bench_stream_reader', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    arrivals = {'handle_poses': [], 'dragon_state': [], 'kinematics/markers': []}
    for topic, msg_type in (('handle_poses', PoseArray), ('dragon_state', DragonState),
                            ('kinematics/markers', MarkerArray)):
        node.create_subscription(msg_type, '%s/%s' % (NAMESPACE, topic),
                                 lambda _, seen=arrivals[topic]: seen.append(time.monotonic()),
                                 100, raw=True)
    proc = RosProcess('dragon_kinematics', 'kinematics_node',
                      '-p', 'publish_rate_hz:=%r' % rate_hz, '-p', 't_end:=300.0',
                      '-p', 'loop:=true', '--log-level', 'warn',
                      namespace=NAMESPACE)
    try:
        deadline = time.monotonic() + 60.0
        while not all(arrivals.values()):
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() > deadline or proc.popen.poll() is not None:
                raise RuntimeError('no frames on every topic: ' + proc.output()[-2000:])
        warm = time.monotonic() + 1.0
        while time.monotonic() < warm:
            executor.spin_once(timeout_sec=0.01)
        for seen in arrivals.values():
            seen.clear()
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    finally:
        proc.stop()
        executor.shutdown()
        node.destroy_node()
    return {topic: np.array(seen) for topic, seen in arrivals.items()}


def summary(seen):
    """Return (messages per second, p99 gap in s) of arrival times."""
    if seen.size < 2:
        return 0.0, float('inf')
    return (seen.size - 1) / (seen[-1] - seen[0]), float(np.percentile(np.diff(seen), 99))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--seconds', type=float, default=8.0)
    parser.add_argument('--rates', type=float, nargs='+', default=[200.0, 400.0])
    args = parser.parse_args()
    import domain_coordinator
    import rclpy
    missed = []
    with domain_coordinator.domain_id() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)  # the node inherits it
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        try:
            print('kinematics node -> raw readers of every topic in another process')
            for rate_hz in args.rates:
                for topic, seen in measure(context, rate_hz, args.seconds).items():
                    rate, gap = summary(seen)
                    wanted = MARKER_RATE_HZ if topic.endswith('markers') else rate_hz
                    if rate_hz == JUDGED_RATE_HZ:
                        judged, ok = True, rate >= TARGET_SHARE * wanted
                    elif rate_hz > JUDGED_RATE_HZ and not topic.endswith('markers'):
                        judged, ok = True, rate >= SUSTAINED_HZ
                    else:
                        judged, ok = False, True
                    if judged and not ok:
                        missed.append('%s at %g Hz' % (topic, rate_hz))
                    print('  requested %5.0f Hz  %-20s received %6.1f Hz (%5.1f%% of %g), gap '
                          'p99 %6.2f ms%s' % (rate_hz, topic, rate, 100.0 * rate / wanted, wanted,
                                              1e3 * gap, (' ok' if ok else ' MISSED')
                                              if judged else ''), flush=True)
        finally:
            rclpy.try_shutdown(context=context)
    if missed:
        print('missed: ' + ', '.join(missed))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
