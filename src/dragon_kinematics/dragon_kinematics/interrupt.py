"""
Cooperative stop of a long core computation: a stop check installed by the caller, polled inside.

Python cannot stop a thread from outside, so a computation that must end early (a request that
timed out, a cancelled goal, a node shutting down) has to end itself.  Whoever runs it installs a
stop check on its thread (``with stop_when(check):``); the long loops of the cores call
``checkpoint()``, which raises ``Interrupted`` as soon as an installed check is true.

Why a thread-local stop check and not a ``should_stop`` parameter.  The long loops sit several
calls deep (the GA calls a design evaluation, which calls a contact search, which places chains
in chunks); a parameter would have to be threaded through every public signature on the way and
every caller in between, and a loop nobody passed it to would stay deaf.  A check installed per
thread reaches every loop the computation runs on that thread, and only those: each planner
request runs on a thread of its own (``dragon_planner.bounded_worker``), so stopping one never
touches another, and code run without a check (tests, scripts) behaves as before.
``contextvars`` would do as well (a new thread starts with an empty context either way); a
``threading.local`` is the plain form of what is meant, one computation per thread.

Cost.  ``checkpoint()`` with no check installed is one attribute look-up (tens of ns); the cores
call it once per batch of work (a chunk of frames, a halving round, a root-finder step, a design
evaluation), never per element, so even a check that takes a lock costs nothing measurable.

Nesting.  Checks stack.  ``checkpoint()`` evaluates every installed check, innermost first, and
the exception carries the scope that fired (``Interrupted.scope``): an inner caller that can end
gracefully on its own stop (the GA answering its best design so far) tells that apart from an
outer one (the worker's time bound) and lets the latter pass.

``Interrupted`` is not a ValueError: the cores' ``except ValueError`` (or ChainError) around a
failing placement must never swallow a stop.
"""

import contextlib
import threading

__all__ = ['checkpoint', 'Interrupted', 'stop_requested', 'stop_when', 'StopToken']

_local = threading.local()


class Interrupted(Exception):
    """A computation ended at a checkpoint because a stop check said so (``reason``)."""

    def __init__(self, reason, scope=None):
        super().__init__(reason)
        self.reason = reason
        self.scope = scope


class StopToken:
    """
    A stop check set from another thread: false until ``request(reason)``, then true.

    Examples
    --------
    >>> token = StopToken()
    >>> bool(token()), token.request('timed out'), bool(token()), token.reason
    (False, None, True, 'timed out')

    """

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


class _Scope:
    def __init__(self, check, reason):
        self.check = check
        self._reason = reason

    @property
    def reason(self):
        return getattr(self.check, 'reason', None) or self._reason


@contextlib.contextmanager
def stop_when(check, reason='stop requested'):
    """
    Install ``check`` (callable, no arguments) as a stop check of this thread for a ``with`` block.

    ``checkpoint()`` on this thread raises ``Interrupted(reason, scope)`` while ``check()`` is
    true; ``reason`` is the check's own ``reason`` attribute if it has one (``StopToken``), else
    the ``reason`` given here.  ``None`` installs nothing (a caller without a stop).  ``with``
    gives the scope, to compare with ``Interrupted.scope``.

    Examples
    --------
    >>> with stop_when(lambda: True, 'enough') as scope:
    ...     try:
    ...         checkpoint()
    ...     except Interrupted as error:
    ...         print(error.reason, error.scope is scope)
    enough True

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
    """Raise ``Interrupted`` if a stop check installed on this thread is true; else return."""
    if getattr(_local, 'stack', None):
        scope = _fired()
        if scope is not None:
            raise Interrupted(scope.reason, scope)


def stop_requested():
    """Whether a stop check installed on this thread is true (for loops that end by themselves)."""
    return bool(getattr(_local, 'stack', None)) and _fired() is not None
