"""
Points of path segments in their polar form, with cos / sin carried along instead of recomputed.

Every segment is X(p) = C + rho (cos a, sin a) with rho = rho0 + rho1 p and a = alpha0 + omega p
(``paths.NativeTables.polar``), so dX/dp = rho1 (cos a, sin a) + omega rho (-sin a, cos a). The
global Newton keeps (cos a, sin a) of every handle and rotates them by each small step
(``rotate``), so only its starting guess pays for trigonometry. Arrays are reused through
``out`` / ``work`` arguments: fresh half-megabyte temporaries cost more than the arithmetic
(page faults after heap trimming).
"""

import numpy as np

__all__ = ['abs_max', 'gather', 'polar_flags', 'polar_xy', 'rotate']


def gather(tables, idx, single):
    """Per-handle polar coefficients: scalars on a one-segment path, else (H, T) arrays."""
    if single:
        return [float(row[0]) for row in tables]
    return [row[idx] for row in tables]


def _is(value, constant):
    return np.isscalar(value) and value == constant


def polar_flags(coef):
    """Return which terms of ``polar_xy`` vanish: (rho0 == 0, centre == 0, omega == 1)."""
    cx, cy, rho0, _, _, omega = coef
    return _is(rho0, 0.0), _is(cx, 0.0) and _is(cy, 0.0), _is(omega, 1.0)


def polar_xy(coef, p, c, s, out=None, work=None, flags=None):
    """
    Return x, y, dx/dp, dy/dp of X = C + rho (c, s), rho = rho0 + rho1 p.

    ``coef``: from ``gather``; c, s: cos and sin of the angle a; ``out`` (4 arrays) and
    ``work`` (2 arrays) of p's shape may be given to reuse memory; ``flags``: ``polar_flags``
    of coef, if known.
    """
    cx, cy, rho0, rho1, _, omega = coef
    if out is None:
        out = tuple(np.empty(p.shape) for _ in range(4))
        work = (np.empty(p.shape), np.empty(p.shape))
    no_rho0, no_centre, unit_omega = polar_flags(coef) if flags is None else flags
    x, y, dx, dy = out
    rho, tmp = work
    np.multiply(p, rho1, out=rho)
    if not no_rho0:
        rho += rho0
    np.multiply(rho, c, out=x)
    np.multiply(rho, s, out=y)
    if not no_centre:
        x += cx
        y += cy
    if not unit_omega:
        rho *= omega                       # now omega * rho
    np.multiply(c, rho1, out=dx)
    np.multiply(rho, s, out=tmp)
    dx -= tmp
    np.multiply(s, rho1, out=dy)
    np.multiply(rho, c, out=tmp)
    dy += tmp
    return x, y, dx, dy


def abs_max(a):
    """Return max |a| of a non-empty array (as a float)."""
    return max(float(a.max()), -float(a.min()))


def _small_angle_terms(da, size, w1, w2, w3):
    """Write cos(da) into w1 and sin(da) into w2 by Taylor series, for |da| <= size < 1e-3."""
    np.multiply(da, da, out=w1)                          # da^2
    if size < 1.4e-4:
        np.multiply(w1, da, out=w2)
        w2 *= -1.0 / 6.0
        w2 += da                                         # sin = da - da^3 / 6
        w1 *= -0.5
        w1 += 1.0                                        # cos = 1 - da^2 / 2
    else:
        np.multiply(w1, -1.0 / 120.0, out=w2)
        w2 += 1.0 / 6.0
        w2 *= w1
        np.subtract(1.0, w2, out=w2)
        w2 *= da                                         # sin to da^5
        np.multiply(w1, 1.0 / 24.0, out=w3)
        w3 -= 0.5
        w1 *= w3
        w1 += 1.0                                        # cos to da^4


def rotate(c, s, da, work=None):
    """
    Rotate (cos a, sin a) in place to (cos, sin) of a + da; no trig for the small Newton steps.

    Taylor terms are dropped once below 1e-17 relative: da^2 / 2 < 5e-17 for |da| < 1e-8,
    da^4 / 24 < 2e-17 for |da| < 1.4e-4, da^6 / 720 < 1.5e-21 for |da| < 1e-3. ``work``: three
    arrays of da's shape to reuse.
    """
    if work is None:
        work = tuple(np.empty(da.shape) for _ in range(3))
    w1, w2, w3 = work
    size = abs_max(da)
    if size < 1e-8:
        np.multiply(s, da, out=w1)
        np.multiply(c, da, out=w2)
        c -= w1
        s += w2
        return
    if size < 1e-3:
        _small_angle_terms(da, size, w1, w2, w3)
    else:
        np.cos(da, out=w1)
        np.sin(da, out=w2)
    np.multiply(c, w2, out=w3)                               # c sin
    c *= w1
    np.multiply(s, w2, out=w2)                               # s sin
    c -= w2
    s *= w1
    s += w3
