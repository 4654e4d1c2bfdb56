"""
Helpers for the reliability suites (fuzz, faults, load, parameters, exposure).

A suite starts each node once per module and talks to it through one client node
(``RosSession``), so a thousand inputs fit in CI time. The figures the suites measure (inputs
tried, faults injected, published vs recorded, RSS, latency) are printed and also kept in
``FIGURES_DIR`` (this pytest run's own folder, set by tests/conftest.py and named at the end of
the run): ``figures.txt`` (one ``key: value`` line per figure, a later value replaces the line)
and ``counts.json`` (inputs tried per suite, and their total).

Expected values come from closed forms of the base scenario, never from the nodes' own output:
the head front handle starts at (8.8, 0) (r = 0.55 m / (2 pi) * 32 pi), consecutive handles are
one link apart (2.86 m behind the head, 1.65 m after that).
"""

import json
import math
import os
import signal
import subprocess
import time

import graph_helpers
from liveness import liveness_s
import numpy as np

# A pathlib.Path set per pytest run (tests/conftest.py); None: figures are only printed.
FIGURES_DIR = None
# Parameter requests (idempotent) are sent again after this long unanswered (see
# RosSession.call): 20x the 0.1 s such a request takes here; a slower answer only means a
# duplicate request, never another verdict.
RESEND_S = 2.0

# Closed forms of the base scenario (pitch 0.55 m, head at theta = 32 pi at t = 0).
HEAD_AT_T0 = (0.55 / (2.0 * math.pi) * 32.0 * math.pi, 0.0)
HEAD_LINK_M = 3.41 - 2.0 * 0.275
BODY_LINK_M = 2.20 - 2.0 * 0.275
N_HANDLES = 224


def expected_links(n_handles=N_HANDLES):
    """Handle-to-handle distances (m), shape (n_handles - 1,), of the default benches."""
    links = np.full(n_handles - 1, BODY_LINK_M)
    links[0] = HEAD_LINK_M
    return links


def links_of(positions):
    """Distances (m) between consecutive rows of an (H, 2+) array of handle positions."""
    positions = np.asarray(positions, dtype=float)
    return np.hypot(*np.diff(positions[:, :2], axis=0).T)


def pose_positions(poses):
    """(H, 2) array of the x, y of a list of geometry_msgs/Pose."""
    return np.array([[p.position.x, p.position.y] for p in poses], dtype=float).reshape(-1, 2)


# --- figures -------------------------------------------------------------------------------


def record_figure(key, value):
    """Print ``reliability: key: value`` and keep the line in FIGURES_DIR (replacing ``key``)."""
    line = '%s: %s' % (key, value)
    print('reliability: ' + line)
    if FIGURES_DIR is None:
        return
    path = FIGURES_DIR / 'figures.txt'
    lines = []
    if path.exists():
        with open(path) as stream:
            lines = [x.rstrip('\n') for x in stream if not x.startswith(key + ': ')]
    lines.append(line)
    with open(path, 'w') as stream:
        stream.write('\n'.join(lines) + '\n')


def record_inputs(suite, count):
    """Keep ``count`` inputs tried by ``suite`` in FIGURES_DIR; print the suite's and the total."""
    counts = {}
    path = None if FIGURES_DIR is None else FIGURES_DIR / 'counts.json'
    if path is not None and path.exists():
        try:
            with open(path) as stream:
                counts = json.load(stream).get('suites', {})
        except (OSError, ValueError):
            counts = {}
    counts[suite] = int(count)
    total = sum(counts.values())
    if path is not None:
        with open(path, 'w') as stream:
            json.dump({'suites': counts, 'total': total}, stream, indent=1, sort_keys=True)
    print('reliability: %d inputs tried (%s)' % (count, suite))
    record_figure('inputs tried: ' + suite, count)
    record_figure('inputs tried: total', total)
    return total


# --- one client for a whole module -----------------------------------------------------------


class RosSession:
    """
    One rclpy context, client node and single-threaded executor, shared by a module's tests.

    ``close()`` destroys everything it made (nodes left behind would haunt the next graph).
    """

    def __init__(self, name='reliability_client'):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds):
        """Spin the executor for ``seconds`` of wall time."""
        deadline = time.monotonic() + seconds
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return
            self.executor.spin_once(timeout_sec=min(left, 0.05))

    def call(self, client, request, timeout, resend_s=None):
        """
        Call a service with a time bound; return (response or None, seconds it took).

        A call that overstays ``timeout`` is forgotten on our side (its late answer is dropped).
        ``resend_s``: for an idempotent request, send it again every ``resend_s`` seconds until
        one is answered. A server whose response writer has not yet matched a new client's
        reader drops the response (rmw_fastrtps waits 100 ms for the match, then gives up with
        "client will not receive response"); a second request, once discovery is done, is
        answered. The verdict does not change: the first answer is taken, the others dropped.
        """
        started = time.monotonic()
        deadline = started + timeout
        futures = [client.call_async(request)]
        while True:
            left = deadline - time.monotonic()
            wait = left if resend_s is None else min(left, resend_s)
            if wait > 0:
                self.executor.spin_until_future_complete(futures[-1], timeout_sec=wait)
            done = [f for f in futures if f.done()]
            if done or time.monotonic() >= deadline:
                break
            futures.append(client.call_async(request))
        elapsed = time.monotonic() - started
        for future in futures:
            if not future.done():
                client.remove_pending_request(future)
        if not done:
            return None, elapsed
        return done[0].result(), elapsed

    def close(self):
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def set_parameters(session, node_path, parameters, timeout=None):
    """
    Set parameters of another node through its ``set_parameters`` service.

    ``parameters``: list of rclpy.parameter.Parameter (any type, also one the node did not
    declare). Return the list of rcl_interfaces SetParametersResult, or None if unanswered.
    """
    from rcl_interfaces.srv import SetParameters
    timeout = liveness_s(0.1) if timeout is None else timeout
    client = session.node.create_client(SetParameters, node_path + '/set_parameters')
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            return None
        response, _ = session.call(
            client, SetParameters.Request(parameters=[p.to_parameter_msg() for p in parameters]),
            timeout, resend_s=RESEND_S)
        return None if response is None else list(response.results)
    finally:
        session.node.destroy_client(client)


def get_parameters(session, node_path, names, timeout=None):
    """Values (Python objects, None if unset) of parameters of another node, by name."""
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python
    timeout = liveness_s(0.1) if timeout is None else timeout
    client = session.node.create_client(GetParameters, node_path + '/get_parameters')
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            return None
        response, _ = session.call(client, GetParameters.Request(names=list(names)), timeout,
                                   resend_s=RESEND_S)
        if response is None:
            return None
        return {name: parameter_value_to_python(value)
                for name, value in zip(names, response.values)}
    finally:
        session.node.destroy_client(client)


# --- processes -------------------------------------------------------------------------------


def is_alive(proc):
    """Whether a RosProcess (or Popen) is still running."""
    popen = getattr(proc, 'popen', proc)
    return popen.poll() is None


def child_pids(pid):
    """Direct children of ``pid`` (from /proc/<pid>/task/*/children); [] once it is gone."""
    children = []
    try:
        tasks = os.listdir('/proc/%d/task' % pid)
    except OSError:
        return children
    for task in tasks:
        try:
            with open('/proc/%d/task/%s/children' % (pid, task)) as stream:
                children += [int(x) for x in stream.read().split()]
        except OSError:
            pass
    return children


def descendants(pid):
    """Every process below ``pid``, breadth first."""
    found, queue = [], [pid]
    while queue:
        for child in child_pids(queue.pop(0)):
            if child not in found:
                found.append(child)
                queue.append(child)
    return found


def environ_of(pid):
    """Return the environment (dict) a process was started with; None if it is gone."""
    try:
        with open('/proc/%d/environ' % pid, 'rb') as stream:
            raw = stream.read()
    except OSError:
        return None
    env = {}
    for item in raw.split(b'\0'):
        if b'=' in item:
            key, _, value = item.partition(b'=')
            env[key.decode(errors='replace')] = value.decode(errors='replace')
    return env


def cmdline_of(pid):
    """Return the argument list of a process; [] if it is gone."""
    try:
        with open('/proc/%d/cmdline' % pid, 'rb') as stream:
            return [a.decode(errors='replace') for a in stream.read().split(b'\0') if a]
    except OSError:
        return []


def rss_kib(pid):
    """Resident set size (KiB) of a process from /proc/<pid>/status; None if it is gone."""
    try:
        with open('/proc/%d/status' % pid) as stream:
            for line in stream:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def kill_tree(pid, sig=signal.SIGKILL):
    """Send ``sig`` to ``pid`` and everything below it (for teardown after a failed test)."""
    for target in [pid] + descendants(pid):
        try:
            os.kill(target, sig)
        except OSError:
            pass


def wait_exit(popen, timeout):
    """Wait for a Popen to exit; return its code or None if it is still running."""
    try:
        return popen.wait(timeout)
    except subprocess.TimeoutExpired:
        return None


# --- bags ------------------------------------------------------------------------------------


def read_bag(path):
    """
    Read a rosbag2 bag with rosbags: {topic: [(receive timestamp ns, raw CDR bytes), ...]}.

    Raises whatever rosbags raises for an unreadable bag (the caller asserts on it).
    """
    from rosbags.rosbag2 import Reader
    messages = {}
    with Reader(path) as reader:
        for connection in reader.connections:
            messages.setdefault(connection.topic, [])
        for connection, timestamp, raw in reader.messages():
            messages[connection.topic].append((timestamp, bytes(raw)))
    return messages


def header_stamp(raw):
    """(sec, nanosec) of the std_msgs/Header that starts a serialized message (CDR, LE)."""
    data = bytes(raw)
    if len(data) < 12:
        raise ValueError('too short for a header: %d bytes' % len(data))
    sec = int.from_bytes(data[4:8], 'little', signed=True)
    nanosec = int.from_bytes(data[8:12], 'little', signed=False)
    return sec, nanosec


# --- the start script --------------------------------------------------------------------------

NODE_EXECUTABLES = {'kinematics': 'kinematics_node', 'collision': 'collision_node',
                    'planner': 'planner_node', 'recorder': 'recorder_node'}


class Bringup(graph_helpers.Bringup):
    """
    The start script (``graph_helpers.Bringup``), and the nodes below it by their processes.

    ``node_pids()`` finds the nodes it launched among its descendants by the executable they
    run.
    """

    def node_pids(self):
        """Return {node name: pid} of the nodes running below the start script now."""
        found = {}
        for pid in descendants(self.pid):
            argv = cmdline_of(pid)
            if len(argv) >= 2 and argv[1] != '-c':
                for name, exe in NODE_EXECUTABLES.items():
                    if os.path.basename(argv[1]) == exe:
                        found[name] = pid
        return found

    def wait_nodes(self, names, timeout, exclude=None):
        """Wait until every node in ``names`` runs (with a pid not in ``exclude``); return pids."""
        exclude = exclude or {}
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and self.popen.poll() is None:
            pids = self.node_pids()
            if all(n in pids and pids[n] != exclude.get(n) for n in names):
                return pids
            time.sleep(0.1)
        return None  # timed out, or the start script has exited

    def kill(self):
        """SIGKILL the start script, everything below it and its session; close the log."""
        if self.popen.poll() is None:
            kill_tree(self.pid)
        try:
            os.killpg(self.pid, signal.SIGKILL)
        except OSError:
            pass
        self.close()


class LimitedRosProcess(graph_helpers.RosProcess):
    """
    An installed node as a child process with an address-space limit (RLIMIT_AS, bytes).

    For fuzzing: a request that makes the node allocate without bound then fails inside the
    node (MemoryError) instead of pushing the whole machine into the OOM killer.
    """

    def __init__(self, package, name, *ros_args, address_space=6 << 30, **options):
        import resource

        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))
        super().__init__(package, name, *ros_args, preexec_fn=limit, **options)
