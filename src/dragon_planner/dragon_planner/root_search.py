"""
Bracketing root finder (Illinois) on a signed margin whose signs are certified.

A threshold search on a yes/no predicate (``line_search``) learns one bit per evaluation, so
it needs log2(width / tolerance) evaluations (18 for the pitch bracket).  When the predicate
comes from a continuous signed margin m(x) (<= 0 infeasible, > 0 feasible; the Bench
Dragon's least clearance over the whole coil-in, in m, as a function of the pitch) the values
themselves say where the sign change is, and regula falsi converges superlinearly.

``illinois`` keeps a bracket [a, b] with m(a) <= 0 < m(b) and:

* takes the regula-falsi estimate r of the bracket, with the Illinois modification (the value
  kept at the end that stayed twice in a row is halved), so one end cannot stagnate;
* evaluates not r itself but r moved towards the end farther from r, so that, once r is
  accurate, the new point replaces that far end from just across the root: the bracket closes
  around the root instead of creeping towards it from one side.  The two steps differ: a
  step to the infeasible side goes ``INFEASIBLE_STEP * tolerance`` below r, a step to the
  feasible side ``FEASIBLE_STEP * tolerance`` above it, so the final bracket is about
  0.88 tolerance wide with the root near its upper end.  A margin close to zero is the
  expensive one to certify (the certified searches halve their steps until the step bound
  clears it): on the pitch margin a contact 8e-7 m deep costs about a fifth of one 3e-8 m
  deep, a clearance of 1.1e-7 m about half of one of 5e-8 m (measured).  The feasible end
  stays close (8e-8 tolerance) so the answer, that end, is within 0.1 tolerance of the root;
* bisects once whenever two steps did not halve the bracket (a flat or kinked margin), so it
  never needs more than about three times the evaluations of bisection (a flat triple root;
  on the smooth pitch margin it never triggers);
* stops when b - a <= tolerance; then ``confirm(b)`` may overrule a feasible verdict the
  margin's value alone did not prove: b becomes the infeasible end, and the search goes on
  from the previous feasible end by bisection with every feasible point confirmed (the
  margin's values are not to be trusted there); answers b, the certified-feasible end.

Why not ``scipy.optimize.brentq``: it returns one abscissa, not the final bracket, and does
not say on which side of the root it lies, so its answer carries no certified verdict; it also
costs the import of ``scipy.optimize`` (about a second on a slow machine, more than the
whole search) for a loop of a dozen lines.  Only the signs of the margin need to be exact
(certified); its values only steer the interpolation, so a value that is slightly off costs
an evaluation, never the verdict.
"""

import math
from typing import Callable, Optional

from dragon_kinematics.arguments import positive, real
from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.roots import illinois_update

from .line_search import SearchResult

#: Steps (fractions of the tolerance) beyond the regula-falsi estimate, to the infeasible
#: and to the feasible side (see above).
INFEASIBLE_STEP = 0.8
FEASIBLE_STEP = 0.08


def illinois(margin: Callable[[float], float], lower: float, upper: float,
             tolerance: float, confirm: Optional[Callable[[float], Optional[float]]] = None,
             max_evaluations: int = 100) -> SearchResult:
    """
    Find the sign change of ``margin`` in [lower, upper] to a bracket of width ``tolerance``.

    Parameters
    ----------
    margin : callable
        x -> signed margin (float): <= 0 infeasible, > 0 feasible, continuous in x.
    lower, upper : float
        The bracket; both ends are evaluated (margin(lower) <= 0 < margin(upper) required).
    tolerance : float
        Width (same unit as x) at which the search stops.
    confirm : callable, optional
        x -> None (the margin's verdict at x stands) or a corrected margin value, called on
        the final feasible end (and again after a correction); its calls are evaluations.
    max_evaluations : int
        Safety cap on margin and confirm calls (a continuous margin needs far fewer).

    Returns
    -------
    SearchResult
        method 'illinois'; ``answer`` is ``upper`` of the final bracket (the feasible end),
        not its midpoint; ``evaluations`` counts margin calls (both ends included) and confirm
        calls.

    Raises
    ------
    ValueError
        For bad bounds or tolerance, a non-finite margin value, ends that do not bracket a
        sign change, or more than ``max_evaluations`` calls.

    Examples
    --------
    >>> r = illinois(lambda x: x * x - 2.0, 0.0, 2.0, 1e-9)
    >>> r.lower < 2.0 ** 0.5 <= r.upper, r.upper - r.lower <= 1e-9, r.evaluations <= 10
    (True, True, True)

    """
    a, b = real('lower', lower), real('upper', upper)
    positive('tolerance', tolerance)
    if not a < b:
        raise ValueError(f'inverted or empty bracket: lower={lower!r} must be < upper={upper!r}')
    search = _Search(margin, confirm, tolerance, max_evaluations)
    search.start(a, b, lower, upper)
    search.narrow()
    while not search.certified(upper):
        search.narrow()
    return SearchResult(method='illinois', answer=search.b, lower=search.a, upper=search.b,
                        iterations=len(search.lows) - 1, evaluations=search.calls,
                        lower_history=tuple(search.lows), upper_history=tuple(search.ups))


class _Search:
    """
    One run of ``illinois``: the bracket [a, b] and its history, the feasible ends, the calls.

    ``feasible_ends`` holds every feasible end the bracket had, newest (smallest) last, for a
    confirm that overrules one; ``kept`` is -1 when a stayed at the last step, +1 when b did;
    ``distrust``: a confirm overruled the margin, so bisect and confirm every feasible point.
    """

    def __init__(self, margin, confirm, tolerance, max_evaluations):
        self.margin, self.confirm = margin, confirm
        self.tolerance, self.max_evaluations = tolerance, max_evaluations
        self.below, self.above = INFEASIBLE_STEP * tolerance, FEASIBLE_STEP * tolerance
        self.calls = 0
        self.confirmed = set()
        self.kept = 0
        self.distrust = False

    def counted(self, fn, x):
        """Return fn(x), counted against the cap; ValueError for a non-finite value."""
        checkpoint()    # each evaluation is a certified coil-in: a requested stop ends here
        self.calls += 1
        if self.calls > self.max_evaluations:
            raise ValueError(f'no convergence within {self.max_evaluations} evaluations')
        v = fn(float(x))
        if v is not None and not math.isfinite(v):
            raise ValueError(f'margin at {x!r} is not finite: {v!r}')
        return v

    def start(self, a, b, lower, upper):
        """Evaluate both ends: ValueError unless margin(a) <= 0 < margin(b) (the bracket)."""
        fa, fb = self.counted(self.margin, a), self.counted(self.margin, b)
        if fa > 0.0:
            raise ValueError(f'lower end {lower!r} is already feasible (margin {fa!r}): '
                             'not a bracket')
        if fb <= 0.0:
            raise ValueError(f'upper end {upper!r} is infeasible (margin {fb!r}): not a bracket')
        self.a, self.fa, self.b, self.fb = a, fa, b, fb
        self.lows, self.ups = [a], [b]
        self.feasible_ends = [(b, fb)]

    def _record(self):
        self.lows.append(self.a)
        self.ups.append(self.b)

    def next_point(self):
        """
        Return the next point: the Illinois step, moved across the root (module docstring).

        The midpoint instead when distrusting the margin or when two steps did not halve the
        bracket; the point stays a quarter of the bracket (or the step) inside its ends.
        """
        a, fa, b, fb = self.a, self.fa, self.b, self.fb
        stalled = len(self.ups) >= 3 and b - a > 0.5 * (self.ups[-3] - self.lows[-3])
        if self.distrust or stalled:
            return 0.5 * (a + b)
        r = b - fb * (b - a) / (fb - fa)
        offset = self.above if b - r > r - a else -self.below
        inset = min(abs(offset), 0.25 * (b - a))
        return min(max(r + offset, a + inset), b - inset)

    def narrow(self):
        """Narrow the bracket until it is at most ``tolerance`` wide."""
        while self.b - self.a > self.tolerance:
            c = self.next_point()
            fc = float(self.counted(self.margin, c))
            if self.distrust and fc > 0.0:
                fc = self.checked(c, fc)
            self.a, self.fa, self.b, self.fb, self.kept = illinois_update(
                self.a, self.fa, self.b, self.fb, c, fc, self.kept)
            if self.b == c:
                self.feasible_ends.append((self.b, self.fb))
            self._record()

    def checked(self, x, v):
        """Return the margin v at x as ``confirm`` corrects it (v when it stands)."""
        corrected = self.counted(self.confirm, x)
        if corrected is None or corrected > 0.0:
            self.confirmed.add(x)
            return v
        return float(corrected)

    def certified(self, upper):
        """
        Confirm the feasible end b: True when it stands (or there is no ``confirm``).

        Otherwise b becomes the infeasible end, the previous feasible end comes back as b, the
        search distrusts the margin from now on, and False says the bracket must be narrowed
        again.
        """
        if self.confirm is None or self.b in self.confirmed:
            return True
        corrected = self.checked(self.b, self.fb)
        if corrected > 0.0:
            return True
        self.feasible_ends.pop()     # b was infeasible after all: the next one is back up
        if not self.feasible_ends:
            raise ValueError(f'upper end {upper!r} is infeasible: not a bracket')
        self.a, self.fa = self.b, corrected
        self.b, self.fb = self.feasible_ends[-1]
        self.kept, self.distrust = 0, True
        self._record()
        return False


__all__ = []
