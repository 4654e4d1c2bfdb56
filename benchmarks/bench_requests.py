"""
Request benchmark: the largest request each service accepts, end to end from another process.

Starts the installed kinematics and planner nodes as processes (through the tests' process helper)
and times, from a Python client in this process, request sent -> response received and
deserialized (median of ``--repeat``), next to the same core computation in this process:
  * kinematics ``~/get_state`` at its limit (20 times) and ``~/get_state_table`` at its limit
    (301 times). Target: within 1 s on a machine 5x slower than the README's, expressed against
    the calibration measured in this run (the 224 x 301 coil-in table core, 15 ms there, so
    75 ms on that machine): end to end <= ``TARGET_RATIO`` (13) calibrations;
  * the planner services with their default (contest) requests. Their sizes are bounded by
    ranges (a 2000 s max_head_speed window, GA population 1000 ...) and, above all, by the
    node's request_timeout_s (60 s): the widest requests compute for up to that long by design.
    Their answers are a few numbers (at most one DragonState), so what must stay cheap is the
    message: serializing and deserializing the answer received, timed in this process (the
    difference end to end - core is dominated by the load of this shared machine), must stay
    <= ``TARGET_RATIO`` calibrations;
  * the default plan_turnaround end to end, its first call: <= ``TARGET_RATIO`` calibrations
    too (issue #23 asked for 0.5 s, printed only).  The node checks the dragon's own design
    (fitness window and whole motion) at start for its latched plan and keeps the verdict, so
    this request answers from it (3.8 calibrations here); "core here" is the same computation
    cold, in this process (22 calibrations here): the target catches the node computing the
    plan again for the request.
Exit status 1 when a target is missed.
Run: make bench (the tests' helpers on PYTHONPATH), or
PYTHONPATH=tests scripts/ros_env.sh python benchmarks/bench_requests.py [--repeat 3]
"""

import argparse
import os
import statistics
import sys
import time

from dragon_bringup.processes import keep_discovery_local
from graph_helpers import RosProcess    # tests/: on PYTHONPATH (the Makefile's bench target)
import numpy as np
from yardsticks import free_domain

keep_discovery_local()  # this process observes the nodes with their discovery range

NAMESPACE = '/bench_requests'
# 1 s on a machine 5x slower than the README's, whose calibration takes 15 ms: 1 / 0.075.
TARGET_RATIO = 13.0
# Issue #23's goal for the default plan_turnaround request, end to end (s): printed only.
PLAN_TURNAROUND_GOAL_S = 0.5


def calibration_s():
    """Best of three: the 224 x 301 coil-in table core in this process (s)."""
    from dragon_kinematics.scenarios import coil_in
    scenario, times = coil_in(), np.linspace(0.0, 300.0, 301)
    best = float('inf')
    for _ in range(3):
        started = time.perf_counter()
        scenario.state(times)
        best = min(best, time.perf_counter() - started)
    return best


def _cases():
    """Return (service path, srv type, request, core call, message cost only) per case."""
    from dragon_collision.contact_search import coil_in_limit
    from dragon_kinematics.kinematics_node import MAX_TABLE_TIMES, MAX_TIMES_PER_REQUEST
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.srv import CoilInLimit, GetState, GetStateTable, MaxHeadSpeed
    from dragon_msgs.srv import PlanTurnaround, SearchPitch
    from dragon_planner.head_speed import max_head_speed
    from dragon_planner.pitch_search import search_pitch
    from dragon_planner.turnaround_search import plan_turnaround
    few = np.linspace(0.0, 300.0, MAX_TIMES_PER_REQUEST)
    table = np.linspace(0.0, 300.0, MAX_TABLE_TIMES)
    return [
        ('kinematics/get_state', GetState, GetState.Request(times=few.tolist()),
         lambda: coil_in().state(few), False),
        ('kinematics/get_state_table', GetStateTable, GetStateTable.Request(times=table.tolist()),
         lambda: coil_in().state(table), False),
        ('planner/max_head_speed', MaxHeadSpeed, MaxHeadSpeed.Request(), max_head_speed, True),
        ('planner/search_pitch', SearchPitch, SearchPitch.Request(), search_pitch, True),
        ('planner/coil_in_limit', CoilInLimit, CoilInLimit.Request(), coil_in_limit, True),
        ('planner/plan_turnaround', PlanTurnaround, PlanTurnaround.Request(),
         lambda: plan_turnaround(pitch=1.7, turnaround_radius=4.5, radius_ratio=2.0,
                                 population=12, generations=12, seed=0), True),
    ]


def _call(node, executor, client, request, bound_s):
    started = time.perf_counter()
    future = client.call_async(request)
    executor.spin_until_future_complete(future, timeout_sec=bound_s)
    seconds = time.perf_counter() - started
    if not future.done():
        client.remove_pending_request(future)
        return seconds, None
    return seconds, future.result()


def message_cost_s(response):
    """Best of three: serialize the response and deserialize it again (s), as rclpy does."""
    from rclpy.serialization import deserialize_message, serialize_message
    best = float('inf')
    for _ in range(3):
        started = time.perf_counter()
        deserialize_message(serialize_message(response), type(response))
        best = min(best, time.perf_counter() - started)
    return best


def run(context, repeat, calib):
    """Time and judge every case (printed as it goes); return the names of missed ones."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    node = rclpy.create_node('bench_requests_client', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    procs = [RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=10.0',
                        '--log-level', 'warn', namespace=NAMESPACE),
             RosProcess('dragon_planner', 'planner_node', '-p', 'request_timeout_s:=600.0',
                        '--log-level', 'warn', namespace=NAMESPACE)]
    missed = []
    try:
        for path, srv, request, core, planner in _cases():
            client = node.create_client(srv, '%s/%s' % (NAMESPACE, path))
            if not client.wait_for_service(timeout_sec=60.0):
                raise RuntimeError('no %s service' % path)
            if not planner:  # warm-up (first-call set-up); planner calls are seconds anyway
                _call(node, executor, client, request, 600.0)
            ends, ok = [], True
            turnaround = path == 'planner/plan_turnaround'
            for _ in range(repeat if turnaround or not planner else 1):
                seconds, response = _call(node, executor, client, request, 600.0)
                ends.append(seconds)
                ok = ok and response is not None and response.success
            message_s = message_cost_s(response) if ok else float('inf')
            started = time.perf_counter()
            core()
            end_s = ends[0] if turnaround else statistics.median(ends)
            if not judge(path, end_s, time.perf_counter() - started, ok,
                         message_s if planner else None, calib):
                missed.append(path)
            if turnaround and not judge_turnaround(ends, ok, calib):
                missed.append(path + ' end to end')
            node.destroy_client(client)
    finally:
        for proc in procs:
            proc.stop()
        executor.shutdown()
        node.destroy_node()
    return missed


def judge(path, end_s, core_s, ok, message_s, calib):
    """Print one case against its target (message_s: judge the message cost); return if met."""
    judged = end_s if message_s is None else message_s
    ratio = judged / calib
    met = ok and ratio <= TARGET_RATIO
    print('  %-28s end to end %7.3f s, core here %7.3f s, %s %7.4f s = %5.2f calibrations '
          '(success %s) %s' % (path, end_s, core_s,
                               'end to end' if message_s is None else 'message cost',
                               judged, ratio, ok, 'ok' if met else 'MISSED'), flush=True)
    return met


def judge_turnaround(ends, ok, calib):
    """Print the default plan_turnaround's end-to-end target; return if it was met."""
    met = ok and ends[0] / calib <= TARGET_RATIO
    print('  %-28s end to end, first call %.3f s = %.1f calibrations (target <= %g; the '
          "issue's goal %g s), later calls %s s %s"
          % ('planner/plan_turnaround', ends[0], ends[0] / calib, TARGET_RATIO,
             PLAN_TURNAROUND_GOAL_S, ' '.join('%.3f' % v for v in ends[1:]),
             'ok' if met else 'MISSED'), flush=True)
    return met


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    import rclpy
    with free_domain() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)  # the nodes inherit it
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        calib = calibration_s()
        print('calibration: 224 x 301 coil-in table core %.1f ms in this process; target: end '
              'to end (planner: the message cost) <= %.0f calibrations = %.2f s here'
              % (1e3 * calib, TARGET_RATIO, TARGET_RATIO * calib), flush=True)
        try:
            missed = run(context, args.repeat, calib)
        finally:
            rclpy.try_shutdown(context=context)
    if missed:
        print('missed: ' + ', '.join(missed))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
