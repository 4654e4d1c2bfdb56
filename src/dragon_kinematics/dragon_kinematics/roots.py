"""
Scalar searches for the cores: a bracketed root and a bounded minimum (no scipy.optimize).

Design notes: docs/kinematics.md#roots
"""

import math

from .interrupt import checkpoint

__all__ = ['bounded_minimum', 'bracketed_root', 'illinois_update']

#: 2 - golden ratio: the golden-section step as a fraction of the larger part.
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))
_SQRT_EPS = math.sqrt(2.2e-16)


def illinois_update(a, fa, b, fb, c, fc, kept):
    """
    Put the new point c (value fc) in place of the bracket end of the same sign.

    Parameters
    ----------
    a, fa, b, fb, c, fc : float
        The bracket [a, b] and the values kept at its ends (of opposite signs); the new point.
    kept : int
        -1 when a stayed at the last update, +1 when b did, 0 at the start; the value of an end
        that stays twice in a row is halved (the Illinois rule against one-sided creeping).

    Returns
    -------
    tuple
        (a, fa, b, fb, kept) after the update.

    """
    if (fc > 0.0) == (fa > 0.0):
        return c, fc, b, (0.5 * fb if kept == 1 else fb), 1
    return a, (0.5 * fa if kept == -1 else fa), c, fc, -1


def bracketed_root(f, lo, hi, xtol, rtol=8.9e-16, max_iter=200):
    """
    Return x in [lo, hi] within ``xtol + rtol * |x|`` of a sign change of ``f``.

    >>> abs(bracketed_root(lambda x: x * x - 2.0, 0.0, 2.0, 1e-12) - 2.0 ** 0.5) < 1e-12
    True

    Parameters
    ----------
    f : callable
        float -> float, continuous on [lo, hi], with f(lo) and f(hi) of opposite signs (a zero
        at an end is returned as it is).
    lo, hi : float
        The bracket, lo < hi.
    xtol, rtol : float
        Absolute and relative tolerance of the answer (same unit as x).
    max_iter : int
        Cap on evaluations of ``f``.

    Returns
    -------
    float
        The midpoint of the final bracket.

    Raises
    ------
    ValueError
        For an empty bracket, ends of the same sign, a non-finite value or no convergence.

    """
    a, b = float(lo), float(hi)
    if not a < b:
        raise ValueError(f'empty bracket [{lo!r}, {hi!r}]')
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if not (math.isfinite(fa) and math.isfinite(fb)) or (fa > 0.0) == (fb > 0.0):
        raise ValueError(f'f({lo!r}) = {fa!r} and f({hi!r}) = {fb!r} do not bracket a root')
    widths = [b - a]
    kept = 0    # -1: a stayed last step, +1: b stayed
    for _ in range(max_iter):
        checkpoint()    # f may be costly (a chain placement): a requested stop ends the search
        if b - a <= xtol + rtol * max(abs(a), abs(b)):
            return 0.5 * (a + b)
        if len(widths) >= 3 and b - a > 0.5 * widths[-3]:
            c = 0.5 * (a + b)
        else:
            c = b - fb * (b - a) / (fb - fa)
            c = min(max(c, a + 0.25 * xtol), b - 0.25 * xtol)
        fc = float(f(c))
        if not math.isfinite(fc):
            raise ValueError(f'f({c!r}) is not finite: {fc!r}')
        if fc == 0.0:
            return c
        a, fa, b, fb, kept = illinois_update(a, fa, b, fb, c, fc, kept)
        widths.append(b - a)
    raise ValueError(f'no root within {max_iter} evaluations')


def bounded_minimum(f, lo, hi, xatol=1e-10, max_iter=500):
    """
    Return (x, f(x)) of a local minimum of ``f`` on [lo, hi], x to about ``xatol``.

    Parameters
    ----------
    f, lo, hi, max_iter
        As ``bracketed_root``'s; a unimodal ``f`` gives its minimum, the ends are not evaluated.
    xatol : float
        Absolute tolerance of x.

    Returns
    -------
    tuple
        (x, f(x)) of the best point found.

    Raises
    ------
    ValueError
        For an empty interval.

    """
    a, b = float(lo), float(hi)
    if not a < b:
        raise ValueError(f'empty interval [{lo!r}, {hi!r}]')
    x = a + _GOLDEN * (b - a)
    brent = _Brent(a, b, x, float(f(x)))
    for _ in range(max_iter):
        checkpoint()
        tol1 = _SQRT_EPS * abs(brent.x) + xatol / 3.0
        if brent.converged(tol1):
            break
        u = brent.next_point(tol1)
        brent.take(u, float(f(u)))
    return brent.x, brent.fx


class _Brent:
    """The state of ``bounded_minimum``: [a, b], points x, w, v (docs/kinematics.md#roots)."""

    def __init__(self, a, b, x, fx):
        self.a, self.b = a, b
        self.x = self.w = self.v = x
        self.fx = self.fw = self.fv = fx
        self.step = self.last = 0.0

    def converged(self, tol1):
        """Whether x lies within 2 tol1 of the middle of an interval that small."""
        return abs(self.x - 0.5 * (self.a + self.b)) <= 2.0 * tol1 - 0.5 * (self.b - self.a)

    def _vertex(self):
        """Return the step from x to the vertex of the parabola through x, w, v, or None."""
        x, w, v, fx, fw, fv = self.x, self.w, self.v, self.fx, self.fw, self.fv
        r = (x - w) * (fx - fv)
        q = (x - v) * (fx - fw)
        p = (x - v) * q - (x - w) * r
        q = 2.0 * (q - r)
        if q > 0.0:
            p = -p
        q = abs(q)
        if abs(p) < abs(0.5 * q * self.last) and q * (self.a - x) < p < q * (self.b - x):
            return p / q
        return None

    def next_point(self, tol1):
        """Return the next point to evaluate: a parabolic step where trusted, else a golden one."""
        middle = 0.5 * (self.a + self.b)
        vertex = self._vertex() if abs(self.last) > tol1 else None
        if vertex is not None:
            self.last, self.step = self.step, vertex
            u = self.x + self.step
            if u - self.a < 2.0 * tol1 or self.b - u < 2.0 * tol1:
                self.step = tol1 if self.x < middle else -tol1
        else:
            self.last = (self.b - self.x) if self.x < middle else (self.a - self.x)
            self.step = _GOLDEN * self.last
        step = self.step
        return self.x + (step if abs(step) >= tol1 else math.copysign(tol1, step))

    def take(self, u, fu):
        """Shrink the interval to the side of x (or u) that holds the minimum; rank x, w, v."""
        if fu <= self.fx:
            if u >= self.x:
                self.a = self.x
            else:
                self.b = self.x
            self.v, self.fv, self.w, self.fw = self.w, self.fw, self.x, self.fx
            self.x, self.fx = u, fu
            return
        if u < self.x:
            self.a = u
        else:
            self.b = u
        if fu <= self.fw or self.w == self.x:
            self.v, self.fv, self.w, self.fw = self.w, self.fw, u, fu
        elif fu <= self.fv or self.v == self.x or self.v == self.w:
            self.v, self.fv = u, fu
