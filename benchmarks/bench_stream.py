"""
Stream benchmark: the kinematics node's rate with a reader on every topic, from another process.

Starts the installed kinematics node as a process (through the tests' process helper) at each
requested ``publish_rate_hz`` and subscribes from this process, raw (no deserialization here), to
``handle_poses``, ``dragon_state`` and ``~/markers``. Reports, per topic, the messages received
per second and the p99 of the gaps between arrivals.

The rate requested is one this machine can afford now: ``yardsticks.affordable_rate_hz`` of the
node's own frame work measured in this process first (``yardsticks.NodeFrameWork``: the chain
at the next time, the yaws, both messages serialized; the median wall time of seven blocks of
frames ``FRAME_SPACING_S`` (0.25 s) apart: 0.4-1.2 ms here, more while other processes share
the machine), i.e. 6 % of a core for that work, at most 200 Hz (the product's need): 50-160
Hz here, 55 Hz on a machine twice as slow.  While the node streams, this process does the
same work again, ``BLOCK_FRAMES`` (10) frames every ``BLOCK_EVERY_S`` (0.5 s), timed in this
thread's CPU time: the window's yardstick, what a frame's work cost on this machine then
(other processes' time slices do not count in it; a slower machine does: the node's CPU per
frame and the work's both doubled for some seconds here, now and then).
Targets (exit status 1 on a miss), all shares of what was requested:
* handle_poses and dragon_state received at >= ``TARGET_SHARE`` (95 %) of the rate (of the
  rate the window's yardstick affords if that is lower: the machine ran slower meanwhile),
  and the markers at >= ``MARKER_SHARE`` (90 %) of what the node's 0.1 s marker period
  allows at that rate (a marker goes with the first frame at least 0.1 s after the last);
* asked for ``OVERLOAD`` (2) x the rate, the node still sends >= ``TARGET_SHARE`` of the rate
  (asked for more than it can do, it must not fall below what it could);
* the node's CPU time per frame (``/proc``, at the rate) <= ``CPU_FRAMES`` (12) x the
  window's yardstick: the whole frame in the node (the work and its ROS side: executor,
  timer, DDS) costs 5-8x the work here; the target catches it some 60 % dearer (e.g.
  messages built as rosidl objects again, several times the work alone).
A missed rate at an affordable request means frames lost in the node (its timer skips periods
it is late for), which a 30 % dearer ROS side makes likely on a loaded core.  A window at the
affordable rate that misses is measured again, a fresh node at a rate measured afresh, up to
``ATTEMPTS`` (3) windows, each printed: a stretch of another session's load does not come back
in every window, frames the node loses do.
Run: make bench (tests/ on PYTHONPATH), or
PYTHONPATH=tests scripts/ros_env.sh python benchmarks/bench_stream.py [--seconds 8]
"""

import argparse
import math
import os
import sys
import time

from dragon_bringup.processes import keep_discovery_local
from graph_helpers import RosProcess    # tests/: on PYTHONPATH (the Makefile's bench target)
import numpy as np
from yardsticks import affordable_rate_hz, free_domain, NodeFrameWork

keep_discovery_local()  # this process observes the nodes with their discovery range

NAMESPACE = '/bench_stream'
TARGET_SHARE = 0.95
MARKER_SHARE = 0.90
OVERLOAD = 2.0
CPU_FRAMES = 12.0
#: Windows at the affordable rate before a miss is a verdict (``main``).
ATTEMPTS = 3
#: The frame work's blocks are taken this far apart (s), over about 1.5 s.
FRAME_SPACING_S = 0.25
#: While the node streams, a block of the frame work here this often (s): ``measure``.
BLOCK_EVERY_S = 0.5
#: Frames of such a block: a few ms in which this process reads nothing (the gaps printed).
BLOCK_FRAMES = 10
# The kinematics node's marker period (s): a marker array with the first frame this long after
# the last one.
MARKER_PERIOD_S = 0.1


def measure(context, rate_hz, seconds, work):
    """
    Start the node at ``rate_hz``, receive ``seconds``: ({topic: s}, node CPU s, frame CPU s).

    Meanwhile ``work`` (``NodeFrameWork``) does a block every ``BLOCK_EVERY_S`` here, timed in
    this thread's CPU time (other threads' and processes' time slices do not count): the
    median is what a frame's work cost on this machine during the window (the readers' queues,
    100 deep, hold what arrives during a block).
    """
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
    cpu_s = 0.0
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
        cpu_s = -process_cpu_s(proc.pid)
        blocks = []
        end = time.monotonic() + seconds
        next_block = time.monotonic() + 0.5 * BLOCK_EVERY_S
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() >= next_block:
                blocks.append(work.block(time.thread_time, BLOCK_FRAMES))
                next_block += BLOCK_EVERY_S
        cpu_s += process_cpu_s(proc.pid)
    finally:
        proc.stop()
        executor.shutdown()
        node.destroy_node()
    return ({topic: np.array(seen) for topic, seen in arrivals.items()}, cpu_s,
            float(np.median(blocks)) if blocks else math.nan)


def process_cpu_s(pid):
    """User + system CPU time (s) of process ``pid`` so far (/proc/PID/stat)."""
    with open('/proc/%d/stat' % pid) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def summary(seen):
    """Return (messages per second, p99 gap in s) of arrival times."""
    if seen.size < 2:
        return 0.0, float('inf')
    return (seen.size - 1) / (seen[-1] - seen[0]), float(np.percentile(np.diff(seen), 99))


def marker_rate_hz(rate_hz):
    """Return the markers' rate (Hz) at a frame rate (a marker >= MARKER_PERIOD_S after one)."""
    return rate_hz / (math.floor(MARKER_PERIOD_S * rate_hz) + 1)


def judge(rate_hz, requested_hz, received, cpu_s, frame_cpu_s):
    """
    Print one window's topics against their targets; return the targets missed.

    ``rate_hz`` the rate asked of the node, ``requested_hz`` the affordable rate asked before
    (``main``), ``frame_cpu_s`` the frame work's CPU time here during the window (``measure``):
    when the machine ran slower meanwhile, the rate judged against is what that affords.
    """
    afforded = min(requested_hz, affordable_rate_hz(frame_cpu_s))
    print('  the frame work here meanwhile %.3f ms CPU: %.0f Hz affordable, judged against %.0f '
          'Hz' % (1e3 * frame_cpu_s, affordable_rate_hz(frame_cpu_s), afforded))
    missed = []
    for topic, seen in received.items():
        rate, gap = summary(seen)
        markers = topic.endswith('markers')
        if rate_hz == requested_hz:
            wanted = marker_rate_hz(afforded) if markers else afforded
            share = MARKER_SHARE if markers else TARGET_SHARE
        elif markers:
            wanted, share = None, None           # not judged when overloaded
        else:
            wanted, share = afforded, TARGET_SHARE
        ok = share is None or rate >= share * wanted
        if not ok:
            missed.append('%s at %.0f Hz' % (topic, rate_hz))
        print('  requested %5.0f Hz  %-20s received %6.1f Hz%s, gap p99 %6.2f ms%s'
              % (rate_hz, topic, rate, '' if wanted is None else ' (%5.1f%% of %.1f)'
                 % (100.0 * rate / wanted, wanted), 1e3 * gap,
                 '' if share is None else ' target >= %.0f%% %s' % (100 * share,
                                                                    'ok' if ok else 'MISSED')),
              flush=True)
    if rate_hz == requested_hz:
        frames = max(received['handle_poses'].size, 1)
        per_frame = cpu_s / frames / frame_cpu_s
        ok = per_frame <= CPU_FRAMES
        print('  node CPU %.0f %% of a core, %.2f ms a frame = %.1f x the frame work (target <= '
              '%g) %s' % (100 * cpu_s / max(np.ptp(received['handle_poses']), 1e-9),
                          1e3 * cpu_s / frames, per_frame, CPU_FRAMES,
                          'ok' if ok else 'MISSED'), flush=True)
        if not ok:
            missed.append('node CPU %.1f x the frame work' % per_frame)
    return missed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--seconds', type=float, default=8.0)
    args = parser.parse_args()
    import rclpy
    missed = []
    with free_domain() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)  # the nodes inherit it
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        try:
            print('kinematics node -> raw readers of every topic in another process')
            work = NodeFrameWork()
            for attempt in range(1, ATTEMPTS + 1):
                frame_s = work.median(spacing_s=FRAME_SPACING_S)
                requested = affordable_rate_hz(frame_s)
                print("window %d: the node's frame work in this process %.3f ms: requested "
                      '%.0f Hz (%.1f %% of a core on it)'
                      % (attempt, 1e3 * frame_s, requested, 100 * requested * frame_s))
                received, cpu_s, window_s = measure(context, requested, args.seconds, work)
                missed = judge(requested, requested, received, cpu_s, window_s)
                if not missed:
                    break
                if attempt < ATTEMPTS:
                    print('  missed in this window: measured again, at the rate the machine '
                          'affords then')
            print('asked for %g x the rate of the last window' % OVERLOAD)
            received, cpu_s, window_s = measure(context, OVERLOAD * requested, args.seconds,
                                                work)
            missed += judge(OVERLOAD * requested, requested, received, cpu_s, window_s)
        finally:
            rclpy.try_shutdown(context=context)
    if missed:
        print('missed: ' + ', '.join(missed))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
