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
    calls = [0]

    def counted(fn, x):
        checkpoint()    # each evaluation is a certified coil-in: a requested stop ends here
        calls[0] += 1
        if calls[0] > max_evaluations:
            raise ValueError(f'no convergence within {max_evaluations} evaluations')
        v = fn(float(x))
        if v is not None and not math.isfinite(v):
            raise ValueError(f'margin at {x!r} is not finite: {v!r}')
        return v

    fa, fb = counted(margin, a), counted(margin, b)
    if fa > 0.0:
        raise ValueError(f'lower end {lower!r} is already feasible (margin {fa!r}): '
                         'not a bracket')
    if fb <= 0.0:
        raise ValueError(f'upper end {upper!r} is infeasible (margin {fb!r}): not a bracket')
    lows, ups = [a], [b]
    feasible_ends = [(b, fb)]   # newest (smallest) last, for a confirm that overrules one
    confirmed = set()
    below, above = INFEASIBLE_STEP * tolerance, FEASIBLE_STEP * tolerance
    kept = 0                    # -1: a stayed last time, +1: b stayed
    distrust = False            # a confirm overruled the margin: bisect, confirm every end

    def checked(x, v):
        corrected = counted(confirm, x)
        if corrected is None or corrected > 0.0:
            confirmed.add(x)
            return v
        return float(corrected)

    while True:
        while b - a > tolerance:
            if distrust or (len(ups) >= 3 and b - a > 0.5 * (ups[-3] - lows[-3])):
                c = 0.5 * (a + b)       # bisect: distrust, or two steps did not halve
            else:
                r = b - fb * (b - a) / (fb - fa)
                offset = above if b - r > r - a else -below
                c = r + offset
                inset = min(abs(offset), 0.25 * (b - a))
                c = min(max(c, a + inset), b - inset)
            fc = float(counted(margin, c))
            if distrust and fc > 0.0:
                fc = checked(c, fc)
            a, fa, b, fb, kept = illinois_update(a, fa, b, fb, c, fc, kept)
            if b == c:
                feasible_ends.append((b, fb))
            lows.append(a)
            ups.append(b)
        if confirm is None or b in confirmed:
            break
        corrected = checked(b, fb)
        if corrected > 0.0:
            break
        feasible_ends.pop()     # b was infeasible after all: the next feasible end is back up
        if not feasible_ends:
            raise ValueError(f'upper end {upper!r} is infeasible: not a bracket')
        a, fa = b, corrected
        b, fb = feasible_ends[-1]
        kept, distrust = 0, True
        lows.append(a)
        ups.append(b)
    return SearchResult(method='illinois', answer=b, lower=a, upper=b,
                        iterations=len(lows) - 1, evaluations=calls[0],
                        lower_history=tuple(lows), upper_history=tuple(ups))


__all__ = ['FEASIBLE_STEP', 'INFEASIBLE_STEP', 'illinois']
