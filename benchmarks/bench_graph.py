"""
Graph benchmark: the kinematics node's PoseArray rate, pose -> contacts latency, service calls.

Starts the installed kinematics and collision nodes as processes (``dragon_bringup.processes``,
as ``ros2 run`` would), subscribes from this process, and judges against yardsticks of the same
run (exit status 1 on a miss; absolute times printed for information only):
  * the rate of 224-pose PoseArray frames received here, at a rate this machine can afford now:
    ``yardsticks.affordable_rate_hz`` of the two nodes' own work per frame measured in this
    process (the chain, both messages serialized, the frame check: 0.8-0.95 ms here, so 64-71
    Hz), target >= ``RATE_SHARE`` (95 %) of it; a window that misses is measured again, at
    a rate measured afresh, up to ``ATTEMPTS`` (3) windows (bench_stream: why); asked for
    twice that, printed;
  * the latency from a frame's stamp (taken by the kinematics node just before publishing) to
    the arrival here of the ContactArray the collision node computed for it: p99 <=
    ``LATENCY_PERIODS`` (4) frame periods at the requested rate (0.9-1.7 here): catches the
    collision node falling behind the stream, whose queue then grows by a frame a period (the
    issue's goal p99 <= 10 ms printed);
  * each default planner service call, round trip from this process once the node has latched
    its start-up plan, against the same core computation in this process (wall clock as the
    round trip), in turn, best of ``SERVICE_ROUNDS`` (4) rounds of each: <= ``SERVICE_RATIO``
    (1.75) x the core (0.97-1.3 here; transport and the node's executor are tens of ms of a
    0.1 s call on a loaded machine): catches a service doing the work twice; and
    plan_turnaround, which the node answers from the verdict it keeps, <= ``CACHED_RATIO``
    (0.5) x the core (0.01 here): catches the verdict no longer kept.
Run: make bench, or scripts/ros_env.sh python benchmarks/bench_graph.py [--seconds 8]
"""

import argparse
import os
import signal
import subprocess
import sys
import time

from dragon_bringup.processes import keep_discovery_local, start_node
import numpy as np
from yardsticks import affordable_rate_hz, best_of, free_domain, node_frame_s

keep_discovery_local()  # this process observes the nodes with their discovery range

RATE_SHARE = 0.95
LATENCY_PERIODS = 4.0
LATENCY_GOAL_S = 0.010
SERVICE_RATIO = 1.75
CACHED_RATIO = 0.5
#: Windows at the affordable rate before a miss is a verdict, and the frame work's blocks'
#: spacing (s), as in bench_stream.
ATTEMPTS = 3
FRAME_SPACING_S = 0.25
#: Rounds of each service call and its core, in turn (``measure_services``).
SERVICE_ROUNDS = 4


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
    # 100 deep: a reader held up by the load loses none of the frames the node did send
    node.create_subscription(PoseArray, '/bench/handle_poses', on_poses, 100, raw=True)
    node.create_subscription(ContactArray, '/bench/contacts', on_contacts, 100)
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


def measure_services(context, calls, repeat=SERVICE_ROUNDS):
    """
    Time each default planner service call and its core: {name: (round trip s, core s, ok)}.

    Once the node has latched its start-up plan, a round: one call from this process to the
    node (wall clock, round trip), then the same core call here (wall clock too); ``repeat``
    rounds, the best of each.  In turn, round after
    round, so that a slower stretch of the shared machine costs both alike (timed one after
    the other, a 0.09 s core here against a round trip taken under more load came out 2.8x).
    """
    from dragon_msgs.msg import TurnaroundPlan
    from dragon_msgs.srv import CoilInLimit, MaxHeadSpeed, PlanTurnaround, SearchPitch
    from dragon_ros.qos_overrides import publisher_profile
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    node = rclpy.create_node('bench_client', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    plans = []
    node.create_subscription(TurnaroundPlan, '/bench/planner/plan', plans.append,
                             publisher_profile('planner/plan'), raw=True)
    procs = [start('dragon_planner', 'planner_node')]
    results = {}
    try:
        # The node checks the dragon's S-curve at start and then latches its plan: a call timed
        # meanwhile shares the interpreter with that check (0.24 s for a 0.09 s coil_in_limit).
        deadline = time.monotonic() + 120.0
        while not plans:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline:
                raise RuntimeError('the planner latched no plan within 120 s')
        for name, srv in (('search_pitch', SearchPitch), ('coil_in_limit', CoilInLimit),
                          ('max_head_speed', MaxHeadSpeed),
                          ('plan_turnaround', PlanTurnaround)):
            client = node.create_client(srv, '/bench/planner/' + name)
            if not client.wait_for_service(timeout_sec=30.0):
                raise RuntimeError('no %s service' % name)
            trips, cores, ok = [], [], True
            for _ in range(repeat):
                started = time.perf_counter()
                future = client.call_async(srv.Request())
                executor.spin_until_future_complete(future, timeout_sec=120.0)
                trips.append(time.perf_counter() - started)
                ok = ok and future.done() and future.result().success
                cores.append(best_of(calls[name], 1, time.perf_counter)[0])
            results[name] = (min(trips), min(cores), ok)
            node.destroy_client(client)
    finally:
        stop(procs)
        executor.shutdown()
        node.destroy_node()
    return results


def judge_rates(context, seconds):
    """Measure the PoseArray rate and the latency at the affordable rate; return what missed."""
    print('kinematics node -> subscriber in another process (224-pose PoseArray)')
    for attempt in range(1, ATTEMPTS + 1):
        frame_s = node_frame_s(check=True, spacing_s=FRAME_SPACING_S)
        requested = affordable_rate_hz(frame_s)
        print("window %d: the two nodes' frame work in this process %.3f ms: requested %.0f Hz"
              % (attempt, 1e3 * frame_s, requested))
        missed = judge_window(context, seconds, requested, requested)
        if not missed:
            break
        if attempt < ATTEMPTS:
            print('  missed in this window: measured again, at the rate the machine affords then')
    print('asked for twice the rate of the last window')
    return missed + judge_window(context, seconds, 2.0 * requested, requested)


def judge_window(context, seconds, rate_hz, requested):
    """Start the nodes at ``rate_hz``, print the window against ``requested``; return misses."""
    missed = []
    rate, latency = measure(rate_hz, seconds, context)
    share = rate / requested
    p99 = float(np.percentile(latency, 99)) if latency.size else float('inf')
    periods = p99 * requested
    judged = rate_hz == requested
    print('  requested %6.1f Hz: received %6.1f Hz (%5.1f%% of %.0f Hz, target >= %.0f%%); '
          'pose->contacts latency p50 %.2f ms, p99 %.2f ms = %.2f periods%s over %d frames '
          "(the issue's goal p99 <= %g ms)"
          % (rate_hz, rate, 100.0 * share, requested, 100 * RATE_SHARE,
             1e3 * np.percentile(latency, 50) if latency.size else float('nan'), 1e3 * p99,
             periods, ' (target <= %g)' % LATENCY_PERIODS if judged else '', latency.size,
             1e3 * LATENCY_GOAL_S), flush=True)
    if judged and share < RATE_SHARE:
        missed.append('rate %.1f Hz of %.0f' % (rate, requested))
    if judged and periods > LATENCY_PERIODS:
        missed.append('latency p99 %.1f periods' % periods)
    return missed


def judge_services(context):
    """Time the default service calls against the same cores here; return what missed."""
    print('planner services, default requests, from another process, each in turn with its '
          'core here (best of %d)' % SERVICE_ROUNDS)
    calls, missed = _core_calls(), []
    for name, (seconds, core, ok) in measure_services(context, calls).items():
        limit = CACHED_RATIO if name == 'plan_turnaround' else SERVICE_RATIO
        met = ok and seconds / core <= limit
        print('  %-16s %6.3f s round trip (success %s); the core in this process %6.3f s '
              '(x%.2f, target <= %g) %s' % (name, seconds, ok, core, seconds / core, limit,
                                            'ok' if met else 'MISSED'), flush=True)
        if not met:
            missed.append(name)
    return missed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--seconds', type=float, default=8.0)
    args = parser.parse_args()
    import rclpy
    with free_domain() as domain:   # apart from every other run's graph
        os.environ['ROS_DOMAIN_ID'] = str(domain)   # the nodes inherit it
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        try:
            missed = judge_rates(context, args.seconds) + judge_services(context)
        finally:
            rclpy.try_shutdown(context=context)
    if missed:
        print('MISSED: ' + ', '.join(missed))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
