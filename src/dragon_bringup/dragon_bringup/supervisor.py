"""
Supervision of the graph's processes: start, watch, restart with backoff, give up, stop in order.

Pure Python (subprocess, threading, signal), no rclpy: a test drives it with ``python -c``
children. ``Supervisor(specs).start()`` spawns every child; a monitor thread then polls them,
marks a child ``up`` (when ``probe(name)`` says so, or after ``ready_after_s`` alive without a
probe), restarts one that exits, whatever its exit code (the graph's nodes run until stopped),
after a backoff of 0.5 s, 1 s, 2 s ... (capped), and gives up on it after ``max_failures``
deaths within ``window_s`` or at once on a configuration-error exit code (2), keeping its last
stderr lines for the reason; a child that exits with a final code (3: it ended for good, a
restart would meet the same cause, such as the recorder's full disk) is not restarted and the
others go on (``ended()``). ``stop()`` brings the children down group by group (lower
``stop_group`` first, so a recorder in group 1 records until the others are gone):
SIGINT, then SIGTERM, then SIGKILL, all within ``timeout_s``.

Every child runs in its own process group (a terminal's Ctrl-C reaches only the supervisor, which
then stops the children in order) and is started through a tiny shim that asks the kernel for
SIGTERM if the supervisor dies (PR_SET_DEATHSIG, Linux), so a SIGKILLed supervisor leaves no
orphans. The kernel sends that signal when the spawning THREAD ends, so all spawning and stopping
happens in the monitor thread, which lives until the children are stopped.
"""

import os
import signal
import subprocess
import sys
import threading
import time

from .supervised_child import ChildRecord, ChildSpec, ChildStatus, ENDED, EXIT_CONFIG_ERROR
from .supervised_child import FAILED
from .supervised_child import GraphError, RESTARTING, RestartPolicy, STARTING, STOPPED, UP

__all__ = ['ChildSpec', 'ChildStatus', 'EXIT_CONFIG_ERROR', 'GraphError', 'RestartPolicy',
           'Supervisor']

# Runs in the child before exec: SIGTERM when the supervisor dies (unless it already has).
_SHIM = ('import ctypes, os, signal, sys\n'
         'ctypes.CDLL(None).prctl(1, signal.SIGTERM, 0, 0, 0)\n'
         'if os.getppid() != int(sys.argv[1]):\n'
         '    sys.exit(1)\n'
         'os.execv(sys.argv[2], sys.argv[2:])\n')


def _print_event(name, message):
    print('dragon_bringup: %s %s' % (name, message), file=sys.stderr, flush=True)


class Supervisor:
    """
    Supervise ``specs``; see the module docstring.

    ``probe(name) -> bool`` (optional, called from the monitor thread) tells whether a child is
    up; ``on_event(name, message)`` receives every state change (default: a line on stderr);
    ``echo(name, line)`` receives every stderr line of a child (None: only kept for reasons).
    """

    def __init__(self, specs, policy=None, probe=None, on_event=_print_event, echo=None,
                 poll_s=0.05, probe_period_s=0.25):
        specs = list(specs)
        names = [s.name for s in specs]
        if not specs or len(set(names)) != len(names):
            raise ValueError('need at least one child and unique names, got %s' % names)
        self.policy = policy or RestartPolicy()
        self._children = [ChildRecord(s) for s in specs]
        self._probe = probe
        self._on_event = on_event or (lambda name, message: None)
        self._echo = echo
        self._poll_s = poll_s
        self._probe_period_s = probe_period_s
        self._cond = threading.Condition()
        self._thread = None
        self._stop_timeout_s = None
        self._stopped = threading.Event()
        self._exit_codes = {}

    # --- public API -------------------------------------------------------------------------

    @property
    def started(self):
        """Whether start() spawned the children (stop() then has something to do)."""
        return self._thread is not None

    def start(self):
        """Check every executable, then spawn all children (monitor thread); GraphError if bad."""
        if self._thread is not None:
            raise GraphError('the graph was started already')
        missing = ['%s: %s' % (c.spec.name, c.spec.argv[0]) for c in self._children
                   if not (os.path.isfile(c.spec.argv[0])
                           and os.access(c.spec.argv[0], os.X_OK))]
        if missing:
            raise GraphError('no executable for ' + '; '.join(missing))
        spawned = threading.Event()
        self._thread = threading.Thread(target=self._monitor, args=(spawned,),
                                        name='graph-monitor', daemon=True)
        self._thread.start()
        spawned.wait()
        return self

    def status(self):
        """Return a ChildStatus per child, in spec order."""
        with self._cond:
            return [c.status() for c in self._children]

    def failed(self):
        """Return the ChildStatus of every child given up on."""
        return [s for s in self.status() if s.state == FAILED]

    def ended(self):
        """Return the ChildStatus of every child that ended for good (a final exit code)."""
        return [s for s in self.status() if s.state == ENDED]

    def stop(self, timeout_s=5.0):
        """Bring every child down (see module docstring); return {name: last exit code}."""
        if self._thread is None:
            return {}
        with self._cond:
            if self._stop_timeout_s is None:
                self._stop_timeout_s = float(timeout_s)
            self._cond.notify_all()
        self._stopped.wait(timeout_s + 5.0)
        self._thread.join(1.0)
        return dict(self._exit_codes)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

    # --- monitor thread ---------------------------------------------------------------------

    def _event(self, child, message):
        try:
            self._on_event(child.spec.name, message)
        except Exception:  # noqa: B902  a broken printer must not stop the supervision
            pass

    def _monitor(self, spawned):
        try:
            for child in self._children:
                self._spawn(child)
            spawned.set()
            next_probe = 0.0
            while True:
                with self._cond:
                    if self._stop_timeout_s is not None:
                        break
                now = time.monotonic()
                for child in self._children:
                    self._check(child, now)
                if now >= next_probe:
                    next_probe = now + self._probe_period_s
                    self._run_probe()
                with self._cond:
                    if self._stop_timeout_s is None:
                        self._cond.wait(self._poll_s)
            self._stop_all(self._stop_timeout_s)
        except BaseException:  # noqa: B902  never leave children unsupervised
            self._kill_all()
            raise
        finally:
            spawned.set()
            self._stopped.set()
            with self._cond:
                self._cond.notify_all()

    def _spawn(self, child):
        argv = [sys.executable, '-c', _SHIM, str(os.getpid())] + list(child.spec.argv)
        try:
            proc = subprocess.Popen(argv, env=child.spec.env, stdin=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True, errors='replace',
                                    bufsize=1, process_group=0)
        except OSError as error:
            self._set(child, FAILED, reason='could not start: %s' % error)
            self._event(child, 'could not start: %s' % error)
            return
        child.clear_tail()
        reader = threading.Thread(target=self._read_stderr, args=(child, proc.stderr),
                                  name='stderr-' + child.spec.name, daemon=True)
        reader.start()
        with self._cond:
            if child.spawns:
                child.restarts += 1
            child.spawns += 1
            child.proc, child.reader = proc, reader
            child.started_at = time.monotonic()
            child.state = STARTING
            self._cond.notify_all()
        self._event(child, 'started (pid %d%s)' % (
            proc.pid, ', restart %d' % child.restarts if child.restarts else ''))

    def _read_stderr(self, child, stream):
        for line in stream:
            line = line.rstrip('\n')
            child.add_line(line)
            if self._echo is not None:
                try:
                    self._echo(child.spec.name, line)
                except Exception:  # noqa: B902
                    pass
        stream.close()

    def _set(self, child, state, reason=None):
        with self._cond:
            child.state = state
            if reason is not None:
                child.reason = reason
            self._cond.notify_all()

    def _check(self, child, now):
        if child.state == RESTARTING and now >= child.next_start:
            self._spawn(child)
            return
        if child.state not in (STARTING, UP):
            return
        code = child.proc.poll()
        if code is None:
            if (child.state == STARTING and self._probe is None
                    and now - child.started_at >= self.policy.ready_after_s):
                self._set(child, UP)
                self._event(child, 'up (pid %d)' % child.proc.pid)
            return
        child.reader.join(0.5)  # the last stderr lines explain the death
        child.last_exit_code = code
        child.deaths.append(now)
        while child.deaths and now - child.deaths[0] > self.policy.window_s:
            child.deaths.popleft()
        tail = child.tail()
        last = ('; last stderr: ' + ' | '.join(tail[-5:])) if tail else ''
        if code in self.policy.final_exit_codes:   # its last line says why (one line)
            reason = ('exited with code %d (ended for good): not restarting, the other nodes go '
                      'on%s' % (code, ('; last stderr: ' + tail[-1]) if tail else ''))
            self._set(child, ENDED, reason=reason)
            self._event(child, 'ENDED: ' + reason)
            return
        if code in self.policy.give_up_exit_codes:
            reason = 'exited with code %d (configuration error): not restarting%s' % (code, last)
        elif len(child.deaths) >= self.policy.max_failures:
            reason = ('died %d times within %g s (last exit code %d): giving up%s'
                      % (len(child.deaths), self.policy.window_s, code, last))
        else:
            delay = self.policy.delay_s(len(child.deaths))
            child.next_start = now + delay
            self._set(child, RESTARTING, reason='exit code %d' % code)
            self._event(child, 'exited with code %d; restarting in %g s' % (code, delay))
            return
        self._set(child, FAILED, reason=reason)
        self._event(child, 'FAILED: ' + reason)

    def _run_probe(self):
        if self._probe is None:
            return
        for child in self._children:
            if child.state != STARTING:
                continue
            try:
                ready = bool(self._probe(child.spec.name))
            except Exception:  # noqa: B902  a failing probe means "not known to be up"
                ready = False
            if ready and child.proc.poll() is None:
                self._set(child, UP)
                self._event(child, 'up (pid %d)' % child.proc.pid)

    def _stop_all(self, timeout_s):
        deadline = time.monotonic() + max(timeout_s - 0.2, 0.1)
        for child in self._children:
            if child.state == RESTARTING:
                self._set(child, STOPPED)
        groups = sorted({c.spec.stop_group for c in self._children})
        for index, group in enumerate(groups):
            members = [c for c in self._children if c.spec.stop_group == group
                       and c.proc is not None and c.proc.poll() is None]
            budget = (deadline - time.monotonic()) / (len(groups) - index)
            started = time.monotonic()
            for sig, share in ((signal.SIGINT, 0.6), (signal.SIGTERM, 0.85), (signal.SIGKILL, 1)):
                alive = [c for c in members if c.proc.poll() is None]
                for child in alive:
                    self._signal(child.proc, sig)
                end = started + share * budget
                while any(c.proc.poll() is None for c in alive) and time.monotonic() < end:
                    time.sleep(0.02)
            for child in members:
                try:
                    child.proc.wait(0.5)
                except subprocess.TimeoutExpired:
                    pass
        for child in self._children:
            if child.proc is not None:
                code = child.proc.poll()
                self._exit_codes[child.spec.name] = code
                if child.state not in (FAILED, ENDED):
                    child.last_exit_code = code
                    self._set(child, STOPPED)
                    self._event(child, 'stopped (exit code %s)' % code)
            if child.reader is not None:
                child.reader.join(0.5)

    def _kill_all(self):
        for child in self._children:
            if child.proc is not None and child.proc.poll() is None:
                self._signal(child.proc, signal.SIGKILL)

    @staticmethod
    def _signal(proc, sig):
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            try:
                proc.send_signal(sig)
            except ProcessLookupError:
                pass
