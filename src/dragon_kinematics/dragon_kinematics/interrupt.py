"""
Cooperative stop of a long core computation: a stop check installed by the caller, polled inside.

Design notes: docs/kinematics.md#interrupt
"""

import contextlib
import threading
import time

__all__ = ['checkpoint', 'deadline_after', 'Interrupted', 'stop_when', 'StopToken']

_local = threading.local()


class Interrupted(Exception):
    """
    A computation ended at a checkpoint because a stop check said so (not a ValueError).

    Parameters
    ----------
    reason : str
        The check's own ``reason``, else the one given to ``stop_when``.
    scope : object, optional
        The ``stop_when`` scope whose check fired.

    """

    def __init__(self, reason, scope=None):
        super().__init__(reason)
        self.reason = reason
        self.scope = scope


class StopToken:
    """A stop check set from another thread: false until ``request(reason)``, then true."""

    def __init__(self):
        self.reason = None
        self._event = threading.Event()

    def request(self, reason='stop requested'):
        """Ask the computation watching this token to stop (first reason kept)."""
        if not self._event.is_set():
            self.reason = reason
            self._event.set()

    def __call__(self):
        return self._event.is_set()

    def wait(self, seconds):
        """Wait up to ``seconds`` (s) for a stop request; return whether there is one."""
        return self._event.wait(max(0.0, seconds))


class _Scope:
    def __init__(self, check, reason):
        self.check = check
        self._reason = reason

    @property
    def reason(self):
        return getattr(self.check, 'reason', None) or self._reason


def deadline_after(seconds):
    """
    Return a stop check (no arguments) that turns true ``seconds`` (s) from now.

    Parameters
    ----------
    seconds : float
        From now, on the monotonic clock.

    Returns
    -------
    callable
        False until the deadline, true from then on.

    Examples
    --------
    >>> deadline_after(60.0)(), deadline_after(-1.0)()
    (False, True)

    """
    deadline = time.monotonic() + seconds

    def past():
        return time.monotonic() > deadline
    return past


@contextlib.contextmanager
def stop_when(check, reason='stop requested'):
    """
    Install ``check`` as a stop check of this thread for a ``with`` block.

    >>> with stop_when(lambda: True, 'enough') as scope:
    ...     try:
    ...         checkpoint()
    ...     except Interrupted as error:
    ...         print(error.reason, error.scope is scope)
    enough True

    Parameters
    ----------
    check : callable or None
        No arguments; ``checkpoint()`` raises ``Interrupted(reason, scope)`` while it is true.
        None installs nothing (a caller without a stop).
    reason : str
        Unless the check has a ``reason`` of its own (``StopToken``).

    Yields
    ------
    scope
        To compare with ``Interrupted.scope`` (None when nothing is installed).

    """
    if check is None:
        yield None
        return
    scope = _Scope(check, reason)
    stack = getattr(_local, 'stack', None)
    if stack is None:
        stack = _local.stack = []
    stack.append(scope)
    try:
        yield scope
    finally:
        stack.remove(scope)


def _fired():
    for scope in reversed(getattr(_local, 'stack', None) or ()):
        if scope.check():
            return scope
    return None


def checkpoint():
    """
    Raise ``Interrupted`` if a stop check installed on this thread is true; else return.

    Raises
    ------
    Interrupted
        With the reason and scope of the innermost check that is true.

    """
    if getattr(_local, 'stack', None):
        scope = _fired()
        if scope is not None:
            raise Interrupted(scope.reason, scope)


def stop_requested():
    """Whether a stop check installed on this thread is true (for loops that end by themselves)."""
    return bool(getattr(_local, 'stack', None)) and _fired() is not None
