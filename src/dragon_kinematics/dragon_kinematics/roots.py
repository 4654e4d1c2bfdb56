"""
A bracketed scalar root (Illinois regula falsi with a bisection safeguard), for the cores.

Written here instead of calling ``scipy.optimize.brentq``: importing ``scipy.optimize`` costs
0.5-1.5 s on a loaded 2-core machine, more than a whole contest question (the coil-in limit
search takes 0.1-0.3 s), and the cores need nothing else from it.  The method: regula falsi on
the bracket, the value at an end that stayed twice in a row halved (Illinois), and a bisection
whenever two steps did not halve the bracket, so it converges superlinearly on smooth functions
and never needs more than about three times the steps of bisection.
"""

import math

__all__ = ['bracketed_root']


def bracketed_root(f, lo, hi, xtol, rtol=8.9e-16, max_iter=200):
    """
    Return x in [lo, hi] within ``xtol + rtol * |x|`` of a sign change of ``f``.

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

    Examples
    --------
    >>> abs(bracketed_root(lambda x: x * x - 2.0, 0.0, 2.0, 1e-12) - 2.0 ** 0.5) < 1e-12
    True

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
        if (fc > 0.0) == (fa > 0.0):
            a, fa = c, fc
            if kept == 1:
                fb *= 0.5
            kept = 1
        else:
            b, fb = c, fc
            if kept == -1:
                fa *= 0.5
            kept = -1
        widths.append(b - a)
    raise ValueError(f'no root within {max_iter} evaluations')
