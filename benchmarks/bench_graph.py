"""
Graph benchmark: the kinematics node's sustained PoseArray rate and pose -> contacts latency.

Starts the installed kinematics and collision nodes as processes (as ``ros2 run`` would),
subscribes from this process, and reports
  * the rate of 224-pose PoseArray frames received here at each requested publish rate
    (target: >= 200 Hz sustained),
  * the latency from a frame's stamp (taken by the kinematics node just before publishing) to
    the arrival here of the ContactArray the collision node computed for it (p50, p99; goal
    p99 <= 10 ms).
Run: scripts/ros_env.sh python benchmarks/bench_graph.py [--seconds 10]
"""

import argparse
import os
import signal
import subprocess
import sys
import time

from ament_index_python.packages import get_package_prefix
import numpy as np

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def start(package, executable, *params):
    path = os.path.join(get_package_prefix(package), 'lib', package, executable)
    args = [path, '--ros-args', '-r', '__ns:=/bench', '--log-level', 'warn']
    for name, value in params:
        args += ['-p', '%s:=%s' % (name, value)]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop(procs):
    for proc in procs:
        proc.send_signal(signal.SIGINT)
    for proc in procs:
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()


def measure(rate_hz, seconds, context):
    """Start the two nodes, receive for ``seconds``; return (frames/s, latencies in s)."""
    import rclpy
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    from rclpy.executors import SingleThreadedExecutor
    node = rclpy.create_node('bench_observer', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    arrivals, latencies = [], []

    def on_poses(data):
        arrivals.append(time.monotonic())

    def on_contacts(msg):
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        latencies.append(time.time() - stamp)
    node.create_subscription(PoseArray, '/bench/handle_poses', on_poses, 10, raw=True)
    node.create_subscription(ContactArray, '/bench/contacts', on_contacts, 10)
    procs = [start('dragon_kinematics', 'kinematics_node', ('publish_rate_hz', rate_hz),
                   ('time_scale', 1.0), ('t_start', 0.0), ('t_end', 400.0)),
             start('dragon_collision', 'collision_node')]
    try:
        warmup = time.monotonic() + 3.0
        while time.monotonic() < warmup or not arrivals:
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() > warmup + 20.0:
                raise RuntimeError('no frames arrived')
        arrivals.clear()
        latencies.clear()
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    finally:
        stop(procs)
        executor.shutdown()
        node.destroy_node()
    rate = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0]) if len(arrivals) > 1 else 0.0
    return rate, np.array(latencies)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--seconds', type=float, default=8.0)
    parser.add_argument('--rates', type=float, nargs='+', default=[50.0, 200.0, 400.0])
    args = parser.parse_args()
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        print('kinematics node -> subscriber in another process (224-pose PoseArray)')
        for rate_hz in args.rates:
            rate, latency = measure(rate_hz, args.seconds, context)
            line = '  requested %6.1f Hz: received %6.1f Hz (%5.1f%%)' % (
                rate_hz, rate, 100.0 * rate / rate_hz)
            if latency.size:
                line += ('; pose->contacts latency p50 %.2f ms, p99 %.2f ms over %d frames'
                         % (1e3 * np.percentile(latency, 50), 1e3 * np.percentile(latency, 99),
                            latency.size))
            print(line, flush=True)
    finally:
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())
