"""
The global Newton of the chain: all handles of all frames at once, in native parameters (m).

Design notes: docs/kinematics.md#chain_newton. ``rotate`` turns (1, 0) by pi / 3:

>>> c, s = np.array([1.0]), np.array([0.0])
>>> rotate(c, s, np.array([math.pi / 3.0]))
>>> c.round(12).tolist(), s.round(12).tolist(), round(3.0 ** 0.5 / 2.0, 12)
([0.5], [0.866025403784], 0.866025403784)
"""

import math

import numpy as np

from .interrupt import checkpoint

__all__ = []


def gather(tables, idx, single):
    """Per-handle polar coefficients: scalars when every handle is on one row, else (H, T)."""
    if single:
        row0 = idx.flat[0]
        return [float(row[row0]) for row in tables]
    return [row[idx] for row in tables]


def _is(value, constant):
    return np.isscalar(value) and value == constant


def polar_flags(coef):
    """Return which terms of ``polar_xy`` vanish: (rho0 == 0, centre == 0, omega == 1)."""
    cx, cy, rho0, _, _, omega = coef[:6]
    return _is(rho0, 0.0), _is(cx, 0.0) and _is(cy, 0.0), _is(omega, 1.0)


def polar_xy(coef, p, c, s, out=None, work=None, flags=None):
    """Return x, y, dx/dp, dy/dp of X = C + rho (c, s), rho = rho0 + rho1 p (``out``: reuse)."""
    cx, cy, rho0, rho1, _, omega = coef[:6]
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
    """Rotate (cos a, sin a) in place to a + da (``work``: 3 arrays to reuse); no trig if small."""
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


def _sag(route, idx, p, d_col):
    """Arc length (m) each chord falls short of its arc, summed from the head, (H - 1, T)."""
    kappa = route.curvature_at(idx, p)
    k_mid = 0.5 * np.abs(kappa[:-1] + kappa[1:])
    kd2 = (k_mid * d_col) ** 2
    if float(np.max(kd2)) < 0.25:
        # series of (2 / k) asin(k d / 2) - d, next term 5 (kd)^6 d / 7168 < 3e-6 d
        return np.cumsum(d_col * kd2 * ((1.0 / 24.0) + kd2 * (3.0 / 640.0)), axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        arc = np.where(kd2 < 1e-8, d_col,
                       2.0 * np.arcsin(np.minimum(0.5 * k_mid * d_col, 1.0)) / k_mid)
    return np.cumsum(arc - d_col, axis=0)


def _starting_guess(route, s0, d):
    """Return (idx, p, coef): the arc-length guess corrected for each chord's sag (``gather``)."""
    s_guess = s0[None, :] - np.concatenate(([0.0], np.cumsum(d)))[:, None]
    idx, p = route.native(s_guess, rough=True)
    p[0] = route.native(s0)[1]
    extra = _sag(route, idx, p, d[:, None])
    rows = route.rows(idx)
    coef = gather(route.newton_table, idx, isinstance(rows, int))
    rho0, rho1, omega, sign = (c if isinstance(rows, int) else c[1:]
                               for c in (coef[2], coef[3], coef[5], coef[8]))
    rho = rho0 + rho1 * p[1:]
    du_dp = np.sqrt(rho1 * rho1 + (omega * rho) ** 2) * sign
    p[1:] -= extra / du_dp
    return idx, p, coef[:8]


class _Workspace:
    """Arrays reused by every iteration on columns of one shape (H, T')."""

    def __init__(self, shape):
        link_shape = (shape[0] - 1, shape[1])
        self.out4 = tuple(np.empty(shape) for _ in range(4))
        self.work2 = (np.empty(shape), np.empty(shape))
        self.ux, self.uy, self.f, self.front, self.back, self.prod, self.w = (
            np.empty(link_shape) for _ in range(7))
        self.rotation = (self.ux, self.uy, self.f)      # free again once the step is known


class _Columns:
    """The columns still iterating: idx, p, c, s (H, T'), coef, ``active`` (T',) column numbers."""

    def __init__(self, idx, p, c, s, coef, active):
        self.idx, self.p, self.c, self.s, self.coef, self.active = idx, p, c, s, coef, active

    def keep(self, keep, single):
        """Return the columns ``keep`` (bool, (T',)) of these as a new _Columns."""
        coef = self.coef if single else [row[:, keep] for row in self.coef]
        return _Columns(self.idx[:, keep], self.p[:, keep], self.c[:, keep], self.s[:, keep],
                        coef, self.active[keep])

    def write_back(self, full, single):
        """Copy these columns into the columns ``active`` of ``full`` (a _Columns of all)."""
        cols = self.active
        full.p[:, cols], full.c[:, cols] = self.p, self.c
        full.s[:, cols], full.idx[:, cols] = self.s, self.idx
        if not single:
            for row, full_row in zip(self.coef, full.coef):
                full_row[:, cols] = row


def _step(cols, d2, ws, flags):
    """Return the Newton step (H - 1, T') in ``ws.w`` and dx, dy (H, T'): dX/dp before it."""
    x, y, dx, dy = polar_xy(cols.coef, cols.p, cols.c, cols.s, ws.out4, ws.work2, flags)
    ux, uy, f, front, back, prod, w = ws.ux, ws.uy, ws.f, ws.front, ws.back, ws.prod, ws.w
    np.subtract(x[:-1], x[1:], out=ux)
    np.subtract(y[:-1], y[1:], out=uy)
    np.multiply(ux, ux, out=f)
    np.multiply(uy, uy, out=w)
    f += w
    f -= d2
    np.multiply(ux, dx[:-1], out=front)
    np.multiply(uy, dy[:-1], out=w)
    front += w
    np.multiply(ux, dx[1:], out=back)
    np.multiply(uy, dy[1:], out=w)
    back += w
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        front /= back
        np.cumprod(front, axis=0, out=prod)
        back *= prod
        back *= 2.0
        f /= back
        delta = np.cumsum(f, axis=0, out=w)
        delta *= prod
    return delta, dx, dy


def _limit_step(delta, d_col, dx, dy):
    """Limit every handle's move to a quarter of its link (then iterate again)."""
    with np.errstate(invalid='ignore', divide='ignore'):
        limit = (0.25 * d_col) / np.sqrt(dx[1:] * dx[1:] + dy[1:] * dy[1:])
    np.clip(delta, -limit, limit, out=delta)


class _LeftTheRow(Exception):
    """A handle of a one-row Newton moved onto another row: solve again with per-handle rows."""


def _outside(route, cols, single):
    """Return the handles (bool, (H, T')) that left their row, or None when none did."""
    p, lo, hi = cols.p, cols.coef[6], cols.coef[7]
    if single:
        if float(p.min()) < lo or float(p.max()) > hi:
            raise _LeftTheRow
        return None
    out = (p < lo) | (p > hi)
    return out if out.any() else None


def _relocate(route, cols, out):
    """Place the handles ``out`` afresh on the row they moved onto (rare)."""
    polar = route.polar
    s_out = np.minimum(route.s_of(cols.idx[out], cols.p[out]), route.s_max)
    new_idx, new_p = route.native(s_out)
    cols.idx[out] = new_idx
    cols.p[out] = new_p
    for row, tab in zip(cols.coef, route.newton_table):
        row[out] = tab[new_idx]
    a_out = polar[4][new_idx] + polar[5][new_idx] * new_p
    cols.c[out] = np.cos(a_out)
    cols.s[out] = np.sin(a_out)


def _advance(route, cols, delta, single, unit_omega, ws):
    """Apply the step to p and rotate cos / sin with it; move handles that left a row."""
    cols.p[1:] += delta
    if not unit_omega:
        delta *= cols.coef[5] if single else cols.coef[5][1:]
    rotate(cols.c[1:], cols.s[1:], delta, ws.rotation)
    out = _outside(route, cols, single)
    if out is not None:
        _relocate(route, cols, out)


def chain_newton(route, s0, d, max_iter=16):
    """
    Solve the chain behind heads s0 (T,) m with links d (H - 1,) m by the global Newton.

    Returns (idx, p, x, y, dx, dy, converged): rows, native parameters, points (m) and dX/dp
    (H, T); per column, whether its last step was below 1e-8 m (else the caller falls back).
    """
    idx, p, coef = _starting_guess(route, s0, d)
    if np.ndim(coef[0]) == 0:
        try:
            return _newton(route, idx, p.copy(), d, max_iter, coef)
        except _LeftTheRow:
            coef = gather(route.newton_table[:8], idx, False)
    return _newton(route, idx, p, d, max_iter, coef)


def _newton(route, idx, p, d, max_iter, coef):
    """Iterate ``chain_newton`` from (idx, p); coef: scalars when every handle is on one row."""
    single = np.ndim(coef[0]) == 0
    a = coef[4] + coef[5] * p
    n_cols = p.shape[1]
    full = cols = _Columns(idx, p, np.cos(a), np.sin(a), coef, np.arange(n_cols))
    d_col = d[:, None]
    d2 = d_col * d_col
    converged = np.zeros(n_cols, dtype=bool)
    failed = np.zeros(n_cols, dtype=bool)
    min_link = float(d.min())
    scale = None
    flags = polar_flags(coef)
    unit_omega = single and coef[5] == 1.0
    ws = None
    for _ in range(max_iter):
        checkpoint()      # a stop reaches a Newton on thousands of frames within a step
        if ws is None:
            ws = _Workspace(cols.p.shape)
        delta, dx, dy = _step(cols, d2, ws, flags)
        if scale is None:       # |dX/dp| (m per unit p) to express steps in metres
            scale = math.sqrt(float(np.max(dx * dx + dy * dy)))
        col_step = np.maximum(delta.max(axis=0), -delta.min(axis=0)) * scale
        if float(col_step.max()) > 0.25 * min_link:
            _limit_step(delta, d_col, dx, dy)
        finite = np.isfinite(col_step)
        if not finite.all():
            failed[cols.active[~finite]] = True
            delta[:, ~finite] = 0.0         # freeze diverged columns, the fallback redoes them
            col_step[~finite] = 0.0
        _advance(route, cols, delta, single, unit_omega, ws)
        # Newton is quadratic here (error after a step ~ step^2 * curvature scale), so after a
        # step below 1e-8 m the remaining error is ~1e-16 m: machine precision
        done = (col_step < 1e-8) | failed[cols.active]
        converged[cols.active] = done & ~failed[cols.active]
        if done.all():
            break
        if done.sum() > 0.3 * done.size:
            if cols is not full:
                cols.write_back(full, single)
            cols, ws = cols.keep(~done, single), None
    if cols is not full:
        cols.write_back(full, single)
    if ws is None or ws.out4[0].shape != full.p.shape:
        ws = _Workspace(full.p.shape)
    x, y, dx, dy = polar_xy(full.coef, full.p, full.c, full.s, ws.out4, ws.work2, flags)
    return full.idx, full.p, x, y, dx, dy, converged
