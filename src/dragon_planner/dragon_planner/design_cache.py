"""
Turnaround design evaluations and whole-motion verdicts, kept across planning requests.

A design's evaluation (``turnaround_design.evaluate_design``) and its whole-motion verdict are
deterministic functions of their arguments, so the planner node keeps them here for every
later request (and its start-up plan) to reuse.
"""

import collections
import threading

from dragon_kinematics.bench import BenchGeometry

from .turnaround_design import evaluate_design, FITNESS_WINDOW, PENALTY_WEIGHT

__all__ = ['DesignCache']


class DesignCache:
    """
    Design evaluations and whole-motion verdicts kept across ``plan_turnaround`` calls.

    Both are deterministic functions of their arguments (every one of them is in the key),
    so a caller that plans again for the same dragon (the planner node, for each request and
    for its start-up plan) reuses them.  At most ``size`` of each are kept (least recently
    used dropped); thread-safe: a design being evaluated in another thread is waited for, not
    evaluated twice (a request right after the node's start waits for its start-up plan).

    >>> from dragon_kinematics.turnaround_shape import TurnaroundShape
    >>> designs, shape = DesignCache(), TurnaroundShape(4.5, (2.0,))
    >>> first = designs.evaluate(1.7, shape)
    >>> designs.evaluate(1.7, shape) is first, len(designs)
    (True, 1)

    Parameters
    ----------
    size : int
        Evaluations, and verdicts, kept at most.

    """

    def __init__(self, size=4096):
        self._size = size
        self._lock = threading.Lock()
        self._evaluations = collections.OrderedDict()
        self._motions = collections.OrderedDict()
        self._pending = {}          # (table, key) -> Event set when its computation ends

    def __len__(self):
        """Return how many evaluations are kept."""
        return len(self._evaluations)

    def evaluate(self, pitch, shape, window=FITNESS_WINDOW, penalty_weight=PENALTY_WEIGHT,
                 geometry=BenchGeometry(), tol=1e-4, circle=None):
        """Return ``evaluate_design`` of these arguments, evaluated once."""
        key = (float(pitch), shape, tuple(float(t) for t in window), float(penalty_weight),
               geometry, float(tol), None if circle is None else float(circle))
        return self._once(self._evaluations, key, lambda: evaluate_design(*key))

    def motion(self, key, compute):
        """Return the whole-motion verdict of ``key`` (``_verified``), ``compute()`` once."""
        return self._once(self._motions, key, compute)

    def _once(self, table, key, compute):
        """Return table[key], computing it here unless another thread is (then wait)."""
        while True:
            with self._lock:
                if key in table:
                    table.move_to_end(key)
                    return table[key]
                running = self._pending.get((id(table), key))
                if running is None:
                    running = self._pending[(id(table), key)] = threading.Event()
                    break
            running.wait()      # computed elsewhere: kept then, or failed (try it here)
        try:
            value = compute()
            with self._lock:
                table[key] = value
                while len(table) > self._size:
                    table.popitem(last=False)
            return value
        finally:
            with self._lock:
                del self._pending[(id(table), key)]
            running.set()
