"""
Threshold line searches on a monotone feasibility predicate.

All searches look for the threshold ``x*`` of a predicate ``feasible(x)`` that is False on
``[lower, x*)`` and True on ``[x*, upper]`` (infeasible below, feasible above, like the pitch
of the Bench Dragon: too tight a spiral collides).  They keep a bracket ``[a, b]`` with ``a``
known (or assumed) infeasible and ``b`` known (or assumed) feasible, stop when
``b - a <= tolerance`` and answer the midpoint, so the answer is within ``tolerance / 2`` of
``x*``.  Whether the predicate really is monotone on the bracket is the caller's business
(for the pitch: ``pitch_search``'s module docstring): on a non-monotone predicate every method
returns *a* sign change, not necessarily the smallest feasible ``x``.

Three methods, compared in ``benchmarks/bench_planner.py``:

* ``improved_golden``: the source paper's improved golden section.  Section points
  ``c = a + resphi * (b - a)`` and ``d = a + b - c`` (``resphi = 2 - phi``); evaluate ``c``:
  feasible -> ``[a, c]``; otherwise evaluate ``d``: feasible -> ``[c, d]``, else ``[d, b]``.
  One or two evaluations per iteration, the interval shrinks to 0.382 or 0.236 of its width.
* ``golden``: the plain (textbook) golden-section minimisation, with its one-point reuse, on
  the surrogate ``phi(x) = x`` if feasible else ``2 * upper - x`` (unimodal with its minimum
  at ``x*``).  One evaluation per iteration, width x 0.618; it cannot exploit a feasible
  ``c`` the way the improved rule does.
* ``bisection``: one evaluation per iteration, width x 0.5, the optimum for a pure yes/no
  predicate in the worst case.

``MonotoneCache`` lets several searches share one set of real predicate evaluations.

A threshold at 0.3 on [0, 1] bisected to a width of 1/8: three halvings, [0, 1/2], [1/4, 1/2],
[1/4, 3/8], one evaluation each:

>>> result = bisection(lambda x: x >= 0.3, 0.0, 1.0, 0.125)
>>> result.lower, result.upper, result.answer, result.evaluations
(0.25, 0.375, 0.3125, 3)
"""

from dataclasses import dataclass
import math
from typing import Callable

from dragon_kinematics.arguments import real
from dragon_kinematics.interrupt import checkpoint

__all__ = ['bisection', 'improved_golden_section', 'MonotoneCache', 'SearchResult',
           'threshold_search']

#: 2 - golden ratio = 1 / phi^2, the fraction of the bracket left of the first section point.
RESPHI = (3.0 - math.sqrt(5.0)) / 2.0

METHODS = ('improved_golden', 'golden', 'bisection')


@dataclass(frozen=True)
class SearchResult:
    """
    Outcome of a threshold search.

    Parameters
    ----------
    method : str
        The method, one of ``METHODS``.
    answer : float
        The midpoint of the final bracket.
    lower, upper : float
        The final bracket, ``upper - lower <= tolerance``.
    iterations : int
        Bracket updates.
    evaluations : int
        Predicate calls, the optional end-point check included.
    lower_history, upper_history : tuple of float
        The bracket after each iteration, the initial one first (length ``iterations + 1``).

    """

    method: str
    answer: float
    lower: float
    upper: float
    iterations: int
    evaluations: int
    lower_history: tuple
    upper_history: tuple


def _validate(lower, upper, tolerance):
    real('lower', lower)
    real('upper', upper)
    real('tolerance', tolerance)
    if not lower < upper:
        raise ValueError(f'inverted or empty bracket: lower={lower!r} must be < upper={upper!r}')
    if tolerance <= 0.0:
        raise ValueError(f'tolerance must be positive, got {tolerance!r}')


class _Counted:
    """Wrap a predicate, count its calls and coerce its answer to bool."""

    def __init__(self, feasible):
        if not callable(feasible):
            raise ValueError('feasible must be callable')
        self._feasible = feasible
        self.calls = 0

    def __call__(self, x):
        checkpoint()    # each evaluation may be a whole coil-in: a requested stop ends here
        self.calls += 1
        return bool(self._feasible(float(x)))


def _start(feasible, lower, upper, tolerance, check_bracket):
    """Validate the arguments, wrap the predicate, check the bracket on request: _Counted."""
    _validate(lower, upper, tolerance)
    counted = _Counted(feasible)
    if check_bracket:
        if counted(lower):
            raise ValueError(f'lower end {lower!r} is already feasible: not a bracket')
        if not counted(upper):
            raise ValueError(f'upper end {upper!r} is infeasible: not a bracket')
    return counted


def _finish(method, counted, lows, ups):
    a, b = lows[-1], ups[-1]
    return SearchResult(method=method, answer=0.5 * (a + b), lower=a, upper=b,
                        iterations=len(lows) - 1, evaluations=counted.calls,
                        lower_history=tuple(lows), upper_history=tuple(ups))


def improved_golden_section(feasible: Callable[[float], bool], lower: float, upper: float,
                            tolerance: float, check_bracket: bool = False) -> SearchResult:
    """
    Run the paper's improved golden-section threshold search.

    Parameters
    ----------
    feasible : callable
        ``feasible(x) -> bool``: False below the threshold and True from it on.
    lower, upper : float
        The bracket, lower < upper, assumed infeasible / feasible at its ends.
    tolerance : float
        The search stops when the bracket is at most this wide (x's unit, > 0).
    check_bracket : bool
        Evaluate both ends first.

    Returns
    -------
    SearchResult

    Raises
    ------
    ValueError
        A bad bracket or tolerance, or ends that do not bracket (``check_bracket``).

    """
    counted = _start(feasible, lower, upper, tolerance, check_bracket)
    a, b = float(lower), float(upper)
    lows, ups = [a], [b]
    while b - a > tolerance:
        c = a + RESPHI * (b - a)
        d = a + b - c
        if counted(c):
            b = c
        elif counted(d):
            a, b = c, d
        else:
            a = d
        lows.append(a)
        ups.append(b)
    return _finish('improved_golden', counted, lows, ups)


def golden_section(feasible: Callable[[float], bool], lower: float, upper: float,
                   tolerance: float, check_bracket: bool = False) -> SearchResult:
    """
    Run the textbook golden-section minimisation on the threshold surrogate.

    The surrogate ``x`` (feasible) / ``2 * upper - x`` (infeasible) is unimodal with its
    minimum at the threshold, so the classic rule ``phi(c) < phi(d) -> [a, d] else [c, b]``
    with reuse of the surviving interior point keeps a valid bracket.  Arguments as in
    ``improved_golden_section``.
    """
    counted = _start(feasible, lower, upper, tolerance, check_bracket)
    a, b = float(lower), float(upper)

    def phi(x):
        return x if counted(x) else 2.0 * upper - x

    lows, ups = [a], [b]
    c = a + RESPHI * (b - a)
    d = a + b - c
    fc, fd = phi(c), phi(d)
    while b - a > tolerance and a < c < d < b:
        # The new point comes from the end points, not as a + b - (kept point): that
        # symmetric rule feeds each point's rounding error into the next and the two points
        # drift out of order after ~40 iterations.
        if fc < fd:
            b, d, fd = d, c, fc
            c = a + RESPHI * (b - a)
            fc = phi(c)
        else:
            a, c, fc = c, d, fd
            d = b - RESPHI * (b - a)
            fd = phi(d)
        lows.append(a)
        ups.append(b)
    return _finish('golden', counted, lows, ups)


def bisection(feasible: Callable[[float], bool], lower: float, upper: float,
              tolerance: float, check_bracket: bool = False) -> SearchResult:
    """
    Bisect the threshold bracket.

    Parameters
    ----------
    feasible, lower, upper, tolerance, check_bracket
        As in ``improved_golden_section`` (ValueError likewise).

    Returns
    -------
    SearchResult

    """
    counted = _start(feasible, lower, upper, tolerance, check_bracket)
    a, b = float(lower), float(upper)
    lows, ups = [a], [b]
    while b - a > tolerance:
        m = 0.5 * (a + b)
        if counted(m):
            b = m
        else:
            a = m
        lows.append(a)
        ups.append(b)
    return _finish('bisection', counted, lows, ups)


class MonotoneCache:
    """
    A threshold predicate with exact monotone inference (False below x*, True from x* on).

    Every real evaluation narrows the known bracket [infeasible, feasible]; an x at or below a
    known-infeasible point is False and at or above a known-feasible one True without calling
    ``feasible`` again (exact when the predicate is monotone, which every threshold search
    already assumes). ``real`` counts the calls that reached ``feasible``.

    Parameters
    ----------
    feasible : callable
        ``feasible(x) -> bool``, the real predicate.

    """

    def __init__(self, feasible):
        self._feasible = feasible
        self.infeasible = -math.inf
        self.feasible = math.inf
        self.real = 0

    def __call__(self, x):
        x = float(x)
        if x <= self.infeasible:
            return False
        if x >= self.feasible:
            return True
        self.real += 1
        ok = bool(self._feasible(x))
        if ok:
            self.feasible = min(self.feasible, x)
        else:
            self.infeasible = max(self.infeasible, x)
        return ok


_BY_NAME = {
    'improved_golden': improved_golden_section,
    'golden': golden_section,
    'bisection': bisection,
}


def threshold_search(feasible: Callable[[float], bool], lower: float, upper: float,
                     tolerance: float, method: str = 'improved_golden',
                     check_bracket: bool = False) -> SearchResult:
    """
    Dispatch to one of ``METHODS`` by name.

    Parameters
    ----------
    feasible, lower, upper, tolerance, check_bracket
        As in ``improved_golden_section``.
    method : str
        One of ``METHODS``.

    Returns
    -------
    SearchResult

    Raises
    ------
    ValueError
        An unknown method, or as in ``improved_golden_section``.

    """
    if method not in _BY_NAME:
        raise ValueError(f'unknown method {method!r}; expected one of {METHODS}')
    return _BY_NAME[method](feasible, lower, upper, tolerance, check_bracket=check_bracket)
