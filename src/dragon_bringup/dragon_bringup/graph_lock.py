"""
One graph per ROS domain and namespace on this host: a lock taken before any node starts.

Two start scripts started together in one domain and namespace both ran: each hears the other
only once DDS discovery has run (seconds), and until then both publish into the same topics.
``take(namespace)`` holds an exclusive ``fcntl.flock`` on a file named by the domain and the
namespace (``lock_path``) in ``LOCK_DIR``, one directory for every user of the host (a DDS
domain is the host's, not a user's). The kernel drops the lock when its holder's process ends,
however it ends (kill -9 included), so no lock is ever left stale; the lock's descriptor is not
inherited by the nodes the holder starts. The holder writes its pid into the file; a second
``take`` raises ``GraphLocked`` naming it. A graph on another host shares no lock: the start
script's probe refuses it once discovered (``graph_probe``).

No rclpy here.
"""

import datetime
import fcntl
import os
import stat
import time
from urllib.parse import quote

from dragon_ros import domain_id

__all__ = ['GraphLock', 'GraphLocked', 'LOCK_DIR', 'lock_path', 'take']

#: Where the locks are: on every Linux host, for every user (the directory is world-writable
#: and sticky, as /tmp itself). ``DRAGON_GRAPH_LOCK_DIR`` names another (a private /tmp of a
#: service is not the host's; the tests use it to play a second host).
LOCK_DIR = '/tmp/dragon_graph_locks'
LOCK_DIR_VARIABLE = 'DRAGON_GRAPH_LOCK_DIR'
#: How long a taker that lost waits for the holder's pid to be written (s): the holder writes
#: it right after taking the lock.
_HOLDER_WAIT_S = 1.0


class GraphLocked(RuntimeError):
    """Another process holds the graph's lock: ``holder`` (its pid and start), ``path``."""

    def __init__(self, namespace, domain, holder, path):
        self.namespace, self.domain, self.holder, self.path = namespace, domain, holder, path
        super().__init__(
            'another graph runs under %s in ROS_DOMAIN_ID %d on this host: %s holds %s; two '
            'graphs in one domain and namespace mix their topics. Stop it, or start this one '
            'in another ROS domain (ROS_DOMAIN_ID: one of 0..%d other than %d); once the start '
            'script takes --namespace, another namespace will do as well'
            % (namespace, domain, holder, path, domain_id.MAX_DOMAIN_ID, domain))


def lock_path(domain, namespace, directory=LOCK_DIR):
    """
    Return the lock file of ``namespace`` in ``domain``.

    >>> lock_path(0, '/dragon', '/tmp/locks')
    '/tmp/locks/domain_0_ns_%2Fdragon.lock'
    """
    name = 'domain_%d_ns_%s.lock' % (int(domain), quote(namespace, safe=''))
    return os.path.join(directory, name)


class GraphLock:
    """A held lock (``take``); ``release()`` (or the end of the process) lets it go."""

    def __init__(self, fd, path):
        self._fd, self.path = fd, path

    def release(self):
        """Let the lock go (idempotent)."""
        if self._fd is not None:
            os.close(self._fd)   # closing the only descriptor drops the flock
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def _open(path):
    """Open (or create) the lock file; read-only if another user created it."""
    flags = os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC
    try:
        fd = os.open(path, os.O_RDWR | flags, 0o666)
    except PermissionError:
        return os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
    try:
        os.fchmod(fd, 0o666)   # despite the umask: any user's start script may take it
    except OSError:
        pass
    return fd


def _lock_dir(directory):
    os.makedirs(directory, exist_ok=True)
    info = os.lstat(directory)
    if not stat.S_ISDIR(info.st_mode):
        raise OSError('%s is not a directory' % directory)
    if info.st_uid == os.getuid() and stat.S_IMODE(info.st_mode) != 0o1777:
        os.chmod(directory, 0o1777)


def _holder(fd):
    """Read the holder's line, waiting a moment for a holder that has just taken the lock."""
    deadline = time.monotonic() + _HOLDER_WAIT_S
    while True:
        text = os.pread(fd, 512, 0).decode('utf-8', 'replace').strip()
        if text or time.monotonic() >= deadline:
            return text or 'a process (pid not written yet)'
        time.sleep(0.02)


def take(namespace, environ=None, directory=None):
    """
    Take the lock of ``namespace`` in the environment's ROS domain; return a GraphLock.

    ``directory``: default ``DRAGON_GRAPH_LOCK_DIR`` of ``environ`` (default ``os.environ``),
    else ``LOCK_DIR``. Raises GraphLocked when another process holds it, ValueError for an
    unusable ROS_DOMAIN_ID (``domain_id.problem``) and OSError when the lock directory cannot
    be used.
    """
    environ = os.environ if environ is None else environ
    directory = directory or environ.get(LOCK_DIR_VARIABLE) or LOCK_DIR
    domain = domain_id.domain(environ)
    _lock_dir(directory)
    path = lock_path(domain, namespace, directory)
    fd = _open(path)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = _holder(fd)
        os.close(fd)
        raise GraphLocked(namespace, domain, holder, path) from None
    except BaseException:
        os.close(fd)
        raise
    started = datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M:%S UTC')
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, ('dragon_bringup pid %d (started %s)\n' % (os.getpid(), started)).encode(),
                  0)
    except OSError:
        pass   # read-only (another user's file): the lock holds all the same
    return GraphLock(fd, path)
