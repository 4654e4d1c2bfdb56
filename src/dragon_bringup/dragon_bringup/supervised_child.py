"""
One supervised child of the graph: its spec, the restart policy, its status and live record.

Plain data for ``supervisor.Supervisor`` (which spawns, watches and stops the children); the
states a child goes through are the constants below.
"""

import collections
from dataclasses import dataclass, field
import threading

from dragon_ros.errors import EXIT_CONFIG_ERROR, EXIT_NO_RESTART

STARTING = 'starting'   # spawned, not yet up
UP = 'up'               # probe says so (or alive for ready_after_s)
RESTARTING = 'restarting'  # died; waiting out the backoff
FAILED = 'failed'       # given up on (see reason)
ENDED = 'ended'         # ended for good by its own choice; the others go on (see reason)
STOPPED = 'stopped'     # brought down by stop()

STDERR_LINES_KEPT = 20


class GraphError(RuntimeError):
    """The graph cannot start (an executable missing, a bad spec)."""


@dataclass(frozen=True)
class ChildSpec:
    """
    One supervised process.

    ``argv[0]`` is an executable path; ``env`` the complete environment (None: inherit);
    ``stop_group``: children stop in increasing group order.
    """

    name: str
    argv: tuple
    env: dict = None
    stop_group: int = 0

    def __post_init__(self):
        if not self.name or not self.argv:
            raise ValueError('a child needs a name and an argv')
        object.__setattr__(self, 'argv', tuple(str(a) for a in self.argv))


@dataclass(frozen=True)
class RestartPolicy:
    """
    When to restart a dead child (times in s) and when to give up on it.

    ``give_up_exit_codes``: the child is given up on at once (the graph cannot run as asked);
    ``final_exit_codes``: the child ended for good, not restarted, and the graph goes on.
    """

    backoff_s: float = 0.5
    backoff_factor: float = 2.0
    max_backoff_s: float = 8.0
    max_failures: int = 4
    window_s: float = 30.0
    ready_after_s: float = 1.0
    give_up_exit_codes: tuple = (EXIT_CONFIG_ERROR,)
    final_exit_codes: tuple = (EXIT_NO_RESTART,)

    def __post_init__(self):
        for name in ('backoff_s', 'max_backoff_s', 'window_s', 'ready_after_s'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0.0 <= value < float('inf')):
                raise ValueError('%s must be finite and >= 0, got %r' % (name, value))
        if not self.backoff_factor >= 1.0:
            raise ValueError('backoff_factor must be >= 1, got %r' % self.backoff_factor)
        if int(self.max_failures) < 1:
            raise ValueError('max_failures must be >= 1, got %r' % self.max_failures)

    def delay_s(self, failures):
        """Backoff (s) before restart after ``failures`` (>= 1) deaths within the window."""
        return min(self.backoff_s * self.backoff_factor ** (failures - 1), self.max_backoff_s)


@dataclass(frozen=True)
class ChildStatus:
    """A snapshot of one child: state, current pid (None when not running), history."""

    name: str
    state: str
    pid: int
    restarts: int
    last_exit_code: int
    reason: str
    stderr_tail: tuple = field(default=())


class ChildRecord:
    """What the supervisor knows of one child: its process, state, deaths and last stderr lines."""

    def __init__(self, spec):
        self.spec = spec
        self.proc = None
        self.reader = None
        self.state = STARTING
        self.restarts = 0
        self.spawns = 0
        self.deaths = collections.deque()
        self.next_start = 0.0
        self.started_at = 0.0
        self.last_exit_code = None
        self.reason = ''
        self._tail = collections.deque(maxlen=STDERR_LINES_KEPT)
        self._tail_lock = threading.Lock()

    def add_line(self, line):
        with self._tail_lock:
            self._tail.append(line)

    def clear_tail(self):
        with self._tail_lock:
            self._tail.clear()

    def tail(self):
        with self._tail_lock:
            return tuple(self._tail)

    def status(self):
        alive = self.proc is not None and self.proc.poll() is None
        return ChildStatus(self.spec.name, self.state, self.proc.pid if alive else None,
                           self.restarts, self.last_exit_code, self.reason, self.tail())
