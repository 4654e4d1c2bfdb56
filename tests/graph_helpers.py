"""
Helpers for cross-package and whole-graph tests: installed executables as processes, graph waits.

Tests never use launch: each test gets its own ``rclpy.Context`` (``ros_context``), every node it
creates passes ``context=`` and is destroyed at teardown, and graph processes are the installed
executables, found and started by the project's one process helper, dragon_bringup.processes
(resolved as ``ros2 run`` resolves them, in the children's environment).
"""

import os
import re
import signal
import subprocess
import sys
import tempfile
import time

from dragon_bringup.processes import child_env, executable, NAMESPACE, node_argv
from liveness import liveness_s

# The start script stops its nodes within its STOP_TIMEOUT_S (5 s, SIGKILL after that); its own
# exit after that is liveness: 20x its expected 0.05 s on a slow machine, or more.
STOP_BOUND_S = 5.0 + liveness_s(0.05)
# Arguments a node started alone by a test needs to run beside other tests' nodes: fixed ports
# would collide with a viewer another xdist worker runs (port 0 lets the kernel pick free ones).
NODE_ARGS = {'viewer': ('-p', 'foxglove_port:=0', '-p', 'page_port:=0')}

__all__ = ['Bringup', 'call_service', 'ChildLog', 'executable', 'NAMESPACE', 'NODE_ARGS',
           'RosProcess', 'wait_for', 'wait_for_node', 'wait_recorded', 'watch_diagnostic']


class ChildLog:
    """
    A child process's output in an unlinked temporary file (a file, never a pipe nobody reads).

    The child writes through ``sink``, opened for appending; ``read()`` uses a second, separate
    open of the file.  Reading through the child's own descriptor would move the offset the
    child writes at (inherited descriptors share it), so output printed while the test reads
    could land over earlier output.
    """

    def __init__(self):
        fd, path = tempfile.mkstemp(prefix='dragon_test_', suffix='.log')
        os.close(fd)
        self.sink = open(path, 'a')
        self._reader = open(path, errors='replace')
        os.unlink(path)

    def read(self):
        """Everything written so far."""
        self._reader.seek(0)
        return self._reader.read()

    def close(self):
        self.sink.close()
        self._reader.close()


class RosProcess:
    """
    An installed node running as a child process; stopped with SIGINT like a terminal would.

    ``prefix`` is a command the node runs under, e.g. ``('ip', 'netns', 'exec', 'A')`` for a
    network namespace (it must exec the node, so that SIGINT reaches it). ``RosProcess.script``
    starts a Python script of the tests the same way.
    """

    def __init__(self, package, name, *ros_args, namespace=NAMESPACE, env=None, prefix=(),
                 **popen_options):
        argv = node_argv(package, name, *ros_args, namespace=namespace)
        self._start(name, list(prefix) + argv, env, **popen_options)

    @classmethod
    def script(cls, path, *args, env=None, prefix=()):
        """Run ``python path args...`` (this interpreter) as a child, like a node."""
        proc = cls.__new__(cls)
        proc._start(os.path.basename(path), list(prefix) + [sys.executable, path] + list(args),
                    env)
        return proc

    def _start(self, name, argv, env, **popen_options):
        self.name = name
        self._log = ChildLog()
        self.popen = subprocess.Popen(argv, env=child_env(env), stdout=self._log.sink,
                                      stderr=subprocess.STDOUT, text=True, **popen_options)

    @property
    def pid(self):
        return self.popen.pid

    def interrupt(self, timeout=None):
        """SIGINT; return (exit code, seconds, output); kill if it overstays ``timeout``."""
        timeout = liveness_s(0.1) if timeout is None else timeout
        if self.popen.poll() is not None:
            return self.popen.returncode, 0.0, self.output()
        started = time.monotonic()
        self.popen.send_signal(signal.SIGINT)
        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
        return self.popen.returncode, time.monotonic() - started, self.output()

    def wait(self, timeout):
        """Wait for the process to end by itself; return (exit code, output); kill on overstay."""
        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
        return self.popen.returncode, self.output()

    def output(self):
        """Everything the process printed so far."""
        return self._log.read()

    def stop(self):
        if self.popen.poll() is None:
            self.interrupt()


class Bringup:
    """
    The installed start script ``dragon_bringup`` as a child process in its own session.

    Output goes to a ``ChildLog``; ``pids(node)`` reads the pids the script announced for a
    node; ``close()`` kills the whole session if it still runs.
    """

    def __init__(self, *args, env=None):
        self._log = ChildLog()
        self.popen = subprocess.Popen(
            [executable('dragon_bringup', 'dragon_bringup')] + list(args),
            env=env if env is not None else os.environ.copy(), stdout=self._log.sink,
            stderr=subprocess.STDOUT, text=True, start_new_session=True)
        self.pid = self.popen.pid

    def output(self):
        """Everything the start script and its nodes printed so far."""
        return self._log.read()

    def pids(self, node):
        """Pids the script announced it started ``node`` with, in order."""
        return [int(p) for p in re.findall(r'dragon_bringup: %s started \(pid (\d+)' % node,
                                           self.output())]

    def interrupt(self, timeout=None):
        """SIGINT to the start script; return (exit code or None, seconds until it exited)."""
        timeout = STOP_BOUND_S if timeout is None else timeout
        started = time.monotonic()
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
        try:
            code = self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            code = None
            seconds = time.monotonic() - started
            # A hang: ask the script for every thread's stack (SIGUSR2), for the failure message.
            try:
                self.popen.send_signal(signal.SIGUSR2)
                self.popen.wait(1.0)
            except (OSError, subprocess.TimeoutExpired):
                pass
            return code, seconds
        return code, time.monotonic() - started

    def close(self):
        """SIGKILL the script's session if it still runs, then close the log."""
        if self.popen.poll() is None:
            try:
                os.killpg(self.pid, signal.SIGKILL)
            except OSError:
                pass
            self.popen.wait()
        self._log.close()


def wait_for(predicate, timeout, executor=None, period=0.05):
    """Spin ``executor`` (if any) until ``predicate()`` is true; return whether it became true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if executor is not None:
            executor.spin_once(timeout_sec=period)
        else:
            time.sleep(period)
    return predicate()


def wait_for_node(node, name, namespace=NAMESPACE, timeout=None, executor=None):
    """Whether node ``namespace/name`` appears in ``node``'s graph view within ``timeout``."""
    timeout = liveness_s(0.5) if timeout is None else timeout
    return wait_for(lambda: (name, namespace) in node.get_node_names_and_namespaces(), timeout,
                    executor)


def call_service(node, executor, client, request, timeout=None):
    """Wait for the server, call it asynchronously, spin until the answer; return it (or None)."""
    timeout = liveness_s(0.3) if timeout is None else timeout
    if not client.wait_for_service(timeout_sec=timeout):
        return None
    future = client.call_async(request)
    executor.spin_until_future_complete(future, timeout_sec=timeout)
    return future.result() if future.done() else None


def watch_diagnostic(node, status, key):
    """
    Subscribe ``node`` to /diagnostics; return (values, subscription).

    ``values`` grows with the integer value ``key`` of every status named ``status`` (e.g.
    'recorder: bag'), in arrival order; destroy the subscription when done.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    values = []

    def on_array(array):
        values.extend(int(kv.value) for s in array.status if s.name == status
                      for kv in s.values if kv.key == key)
    return values, node.create_subscription(DiagnosticArray, '/diagnostics', on_array, 10)


def wait_recorded(node, executor, topic, timeout, recorder='recorder'):
    """
    Whether the recorder reports messages of ``topic`` written within ``timeout`` (s).

    Read from its /diagnostics (1 Hz, value ``messages.<topic>``): what is in the bag, not what a
    test's own subscription saw, which can run ahead of the recorder's discovery.
    """
    written, subscription = watch_diagnostic(node, recorder + ': bag', 'messages.' + topic)
    try:
        return wait_for(lambda: any(n > 0 for n in written), timeout, executor)
    finally:
        node.destroy_subscription(subscription)
