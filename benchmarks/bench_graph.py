"""
Graph benchmark: the kinematics node's sustained PoseArray rate and pose -> contacts latency.

Starts the installed kinematics and collision nodes as processes (``dragon_bringup.processes``,
as ``ros2 run`` would),
subscribes from this process, and reports
  * the rate of 224-pose PoseArray frames received here at each requested publish rate
    (target: >= 200 Hz sustained),
  * the latency from a frame's stamp (taken by the kinematics node just before publishing) to
    the arrival here of the ContactArray the collision node computed for it (p50, p99; goal
    p99 <= 10 ms),
  * each default planner service call, round trip from this process (median of 3), against
    the same core computation in this process (targets: search_pitch 2 s, max_head_speed
    0.5 s).
Run: scripts/ros_env.sh python benchmarks/bench_graph.py [--seconds 10]
"""

import argparse
import signal
import statistics
import subprocess
import sys
import time

from dragon_bringup.processes import keep_discovery_local, start_node
import numpy as np

keep_discovery_local()  # this process observes the nodes with their discovery range


def start(package, executable, *params):
    args = ['--log-level', 'warn']
    for name, value in params:
        args += ['-p', '%s:=%s' % (name, value)]
    return start_node(package, executable, *args, namespace='/bench',
                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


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


def _core_calls():
    """Return the core calls behind the default service calls (the planner node's defaults)."""
    from dragon_collision.contact_search import coil_in_limit
    from dragon_planner.head_speed import max_head_speed
    from dragon_planner.pitch_search import search_pitch
    from dragon_planner.turnaround_search import plan_turnaround
    return {
        'search_pitch': search_pitch,
        'coil_in_limit': coil_in_limit,
        'max_head_speed': max_head_speed,
        'plan_turnaround': lambda: plan_turnaround(pitch=1.7, turnaround_radius=4.5,
                                                   radius_ratio=2.0, population=12,
                                                   generations=12, seed=0),
    }


def measure_services(context, repeat=3):
    """Median round trip (s) of each default planner service call: {name: (s, success)}."""
    from dragon_msgs.srv import CoilInLimit, MaxHeadSpeed, PlanTurnaround, SearchPitch
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    node = rclpy.create_node('bench_client', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    procs = [start('dragon_planner', 'planner_node')]
    results = {}
    try:
        for name, srv in (('search_pitch', SearchPitch), ('coil_in_limit', CoilInLimit),
                          ('max_head_speed', MaxHeadSpeed),
                          ('plan_turnaround', PlanTurnaround)):
            client = node.create_client(srv, '/bench/planner/' + name)
            if not client.wait_for_service(timeout_sec=30.0):
                raise RuntimeError('no %s service' % name)
            times, ok = [], True
            for _ in range(repeat):
                started = time.perf_counter()
                future = client.call_async(srv.Request())
                executor.spin_until_future_complete(future, timeout_sec=120.0)
                times.append(time.perf_counter() - started)
                ok = ok and future.done() and future.result().success
            results[name] = (statistics.median(times), ok)
            node.destroy_client(client)
    finally:
        stop(procs)
        executor.shutdown()
        node.destroy_node()
    return results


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
        print('planner services, default requests, from another process (median of 3)')
        calls = _core_calls()
        for name, (seconds, ok) in measure_services(context).items():
            started = time.perf_counter()
            calls[name]()
            core = time.perf_counter() - started
            print('  %-16s %6.3f s round trip (success %s); the core in this process %6.3f s '
                  '(x%.2f)' % (name, seconds, ok, core, seconds / core), flush=True)
    finally:
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())
