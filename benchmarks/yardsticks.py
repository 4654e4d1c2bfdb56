"""
Yardsticks the benchmarks time in the same run as our code, and the best-of timing they share.

A target is a ratio to a yardstick measured in the same process, interleaved with our code, so
that a machine twice as slow (or a core kept busy) moves both alike; an absolute time is printed
for information only.  The numpy calibrations are fixed work of the kind our cores do, written
here so that nothing of ours is in them (a slower core of ours never loosens its own target):

* ``numpy_small``: a unit is 100 rounds of twenty numpy calls (arithmetic, comparisons, a
  where, reductions, square root and four transcendental functions) on 224-element arrays (one
  chain's handles), the call-bound regime of a frame (placement, frame check, searches): its
  time is the interpreter's and numpy's per-call overhead, as ours is;
* ``numpy_bulk``: a unit is the same twenty calls, five rounds, on 224 x 301 arrays (a contest
  table), the memory-bound regime of the tables.

``interleaved_best`` times several calls in turn, round after round, and keeps the best of each:
a load burst in one round then costs every call alike, and the least disturbed run of each is
the one that measures the code.  Times are CPU times of this process unless a wall clock is
asked for: on a shared machine another process's time slices would otherwise count as ours.

For the nodes' streams, ``affordable_rate_hz(node_frame_s())`` is the rate this machine can
afford to request: a fixed share of a core for the node's own frame work, measured here.
``free_domain()`` reserves the ROS domain of a benchmark's graph; ``idle_cpus()`` finds the CPU
a benchmark's timed processes are best kept on.
"""

import contextlib
import math
import os
import time

import numpy as np

__all__ = ['affordable_rate_hz', 'best_of', 'free_domain', 'idle_cpus', 'interleaved_best',
           'node_frame_s', 'NodeFrameWork', 'numpy_bulk', 'numpy_small', 'STREAM_CAP_HZ']

_RNG = np.random.default_rng(20240906)
_SMALL = _RNG.uniform(-1.0, 1.0, (2, 224))
_BULK = _RNG.uniform(-1.0, 1.0, (2, 224, 301))


def _twenty_calls(x, y, rounds):
    """Run ``rounds`` of twenty numpy calls on x, y (same shape); return a float to keep."""
    total = 0.0
    for _ in range(rounds):
        r = np.sqrt(x * x + y * y)
        a = np.arctan2(y, x)
        c = np.cos(a) * r - 0.5 * np.sin(a)
        d = np.where(c > 0.0, c, -c)
        total += float(d.sum()) + int(np.argmin(d))
        x = np.clip(x + 1e-3 * c, -10.0, 10.0)
        y = np.hypot(y, d) * 0.5
    return total


def numpy_small(units=1):
    """
    Call-bound numpy work: ``units`` x 2,000 calls on 224-element arrays (2 ms a unit, idle).

    A target in calibrations is ours / (time / units); time as many units as ours lasts, so
    that a load burst is as likely to hit either.
    """
    return _twenty_calls(_SMALL[0], _SMALL[1], 100 * units)


def numpy_bulk(units=1):
    """Memory-bound numpy work: ``units`` x 100 calls on 224 x 301 arrays (25 ms a unit, idle)."""
    return _twenty_calls(_BULK[0], _BULK[1], 5 * units)


def best_of(fn, repeat, clock=time.process_time):
    """
    Return (best time s of ``repeat`` calls, the last call's value).

    By default the CPU time of this process: the time slices another process takes of a shared
    core do not count, only the work (``time.perf_counter`` for wall time).
    """
    best, value = math.inf, None
    for _ in range(repeat):
        started = clock()
        value = fn()
        best = min(best, clock() - started)
    return best, value


def interleaved_best(calls, rounds, repeat=1, clock=time.process_time):
    """
    Return {name: best time s}: each call ``repeat`` times per round, in turn, ``rounds``.

    ``calls``: {name: zero-argument callable}; ``repeat`` an int or {name: int}; ``clock`` as
    for ``best_of``.
    """
    best = {name: math.inf for name in calls}
    for _ in range(rounds):
        for name, fn in calls.items():
            count = repeat[name] if isinstance(repeat, dict) else repeat
            best[name] = min(best[name], best_of(fn, count, clock)[0])
    return best


#: The stream benchmarks request at most this rate (Hz): the product's need (docs/running.md).
STREAM_CAP_HZ = 200.0
#: Share of one core that the node's own frame work (computed here in-process) may take at the
#: requested rate; the node's ROS side (executor, serialization into DDS, the timer) costs about
#: five times that work again, the reader in this process about two: at 6 % the node stays
#: near 40 % of a core, so one core kept busy by another process still leaves room for both.
STREAM_FRAME_SHARE = 0.06


class NodeFrameWork:
    """
    The kinematics node's own work on one frame, done in this process.

    A frame: the coil-in chain at the next time (``Scenario.state``), the handle yaws, and both
    messages serialized as the node publishes them (``dragon_ros.cdr``); with ``check`` also
    the collision node's ``check_frame`` of it.  ``block(clock)`` places ``frames`` frames at
    advancing times (as the node does) and returns their mean time, a sustained cost.
    """

    def __init__(self, check=False, frames=30):
        from dragon_collision.frame_check import check_frame
        from dragon_kinematics.scenarios import coil_in
        from dragon_ros.cdr import encode_dragon_state, encode_pose_array
        from dragon_ros.state_messages import handle_yaw
        scenario = coil_in()

        def frame(t):
            state = scenario.state(np.array([t]))
            positions = state.positions[:, 0, :]
            yaw = handle_yaw(positions)
            encode_dragon_state(0, 0, 'map', t, positions, yaw, state.velocities[:, 0, :],
                                state.speeds[:, 0], state.segments[:, 0])
            encode_pose_array(0, 0, 'map', positions, yaw)
            if check:
                check_frame(positions, scenario.geometry)

        self._frame, self.frames, self._next = frame, frames, 0
        frame(0.0)

    def block(self, clock=time.perf_counter, frames=None):
        """Return the mean time (s, by ``clock``) of the next ``frames`` (default: ``frames``)."""
        frames = self.frames if frames is None else frames
        started = clock()
        for _ in range(frames):
            self._frame(0.1 * (self._next % 3000))      # within the coil-in's 300 s
            self._next += 1
        return (clock() - started) / frames

    def median(self, blocks=7, spacing_s=0.0):
        """Return the median wall time (s) a frame of ``blocks`` blocks, ``spacing_s`` apart."""
        means = []
        for block in range(blocks):
            if block:
                time.sleep(spacing_s)
            means.append(self.block())
        return float(np.median(means))


def node_frame_s(check=False, frames=30, blocks=7, spacing_s=0.0):
    """
    Return the in-process cost (s) of one frame of the kinematics node's work, now.

    ``NodeFrameWork(check, frames).median(blocks, spacing_s)``: the median of the blocks' wall
    times, the cost under the machine's load of the moment (what the node will meet).
    ``spacing_s``: a pause between blocks, so that they sample more than one moment (seven
    consecutive blocks gave 0.36-0.93 ms a frame here from one second to the next).
    """
    return NodeFrameWork(check, frames).median(blocks, spacing_s)


def affordable_rate_hz(frame_s):
    """Return the rate (Hz) to request of a node whose own work costs ``frame_s`` a frame."""
    return float(round(min(STREAM_CAP_HZ, STREAM_FRAME_SHARE / frame_s)))


@contextlib.contextmanager
def free_domain():
    """
    Reserve a ROS domain no other run on this machine holds (``domain_coordinator``): yield it.

    The search starts at the caller's ``ROS_DOMAIN_ID`` when it is a domain number (1-100), so
    a user who keeps to a range of domains gets the first free one from there; else at 1.
    """
    import domain_coordinator
    start = os.environ.get('ROS_DOMAIN_ID', '').strip()
    first = int(start) if start.isdigit() and 1 <= int(start) <= 100 else 1
    tried = iter(range(100))

    def selector():
        return (first - 1 + next(tried)) % 100 + 1
    with domain_coordinator.domain_id(selector) as domain:
        yield domain


def idle_cpus(interval_s=1.0):
    """
    Return {CPU: idle share over ``interval_s``} of the CPUs this process may use, idlest first.

    The benchmarks that time whole processes keep them all on the idlest: a process kept on a
    core that another process shares spends CPU time refilling the caches the other evicted (a
    busy loop beside it inflated a 12 s call's CPU time by 17 % here), so two processes left to
    the scheduler could each stay on another core for a whole run and differ by that alone
    (``bench_baseline``); and on one CPU numpy's BLAS starts no threads that spin on the other
    (``bench_startup``).
    """
    def idle():
        with open('/proc/stat') as f:
            rows = [line.split() for line in f if line.startswith('cpu') and line[3] != ' ']
        return {int(row[0][3:]): (int(row[4]) + int(row[5]), sum(map(int, row[1:9])))
                for row in rows}
    before = idle()
    time.sleep(interval_s)
    after = idle()
    share = {cpu: (after[cpu][0] - before[cpu][0]) / max(after[cpu][1] - before[cpu][1], 1)
             for cpu in os.sched_getaffinity(0) if cpu in after}
    return dict(sorted(share.items(), key=lambda item: -item[1]))
