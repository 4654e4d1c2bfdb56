"""
Placing the chain of handles on a path: handle k+1 sits behind handle k at a fixed chord.

Handles are points on a ``PiecewisePath`` given by their arc length s (m). Handle 0 (the head's
front handle) is given; handle k+1 is the point of the path behind handle k (smaller s) whose
straight-line distance to handle k equals link_lengths[k] = d, and among those the NEAREST one.

Why the nearest root, and when it is unique. Let c(sigma) = |P(s_k - sigma) - P(s_k)| for the
arc offset sigma >= 0. Farther roots exist (the chord can come back to d after half a ring) but
they are not where a rigid bench whose two handles ride on the path can be: the dragon starts
with every link spanning a short, nearly straight piece of path and moves continuously, and the
first crossing moves continuously with the head as long as it is a simple root, c'(sigma*) > 0.
So we take the first crossing and certify it: if c increases on (0, sigma*], no nearer root
exists and the root is simple. That holds when the path tangent turns by less than pi/2 over
the link's stretch (every pair of tangents there has a positive dot product), which covers
spiral rings of radius beyond ~2 link lengths (the contest spirals), and on a single circle
for central angles below pi. Otherwise the certificate is sphere tracing: c is 1-Lipschitz
(|dP/ds| = 1) and c(sigma) <= sigma, so stepping sigma <- sigma + (d - c(sigma)) from sigma = d
never jumps over a root, and reaching sigma* proves it is the first.

Algorithm (``place_chain``): a global Newton on all handles of all T frames at once, in the
segments' native parameters (``_newton``); each link then checked (chord, c' > 0 at the rear
handle, certificate). A frame with a failing link keeps its verified links, places the failing
one by the certified link-by-link solver (``_link_behind``: sphere tracing, then Newton) and
solves the chain behind it again. ChainError when a chain cannot be placed.
"""

from dataclasses import dataclass
import math

import numpy as np

from .paths import ArcSegment


class ChainError(ValueError):
    """The chain cannot be placed (head beyond the path, no point behind at the chord...)."""


def _check_links(link_lengths):
    d = np.asarray(link_lengths, dtype=float)
    if d.ndim != 1 or d.size < 1:
        raise ValueError('link_lengths must be a non-empty 1-D array')
    if not np.isfinite(d).all() or (d <= 0.0).any():
        raise ValueError('link_lengths must be finite and positive')
    return d


def _check_head(path, s_head):
    s_head = np.asarray(s_head, dtype=float)
    if s_head.ndim > 1:
        raise ValueError('s_head must be a scalar or a 1-D array (T,)')
    if not np.isfinite(s_head).all():
        raise ValueError('s_head must be finite')
    if (s_head > path.s_max).any():
        raise ChainError(f'head s = {float(np.max(s_head)):.6g} m is beyond the end of the path '
                         f'(s_max = {path.s_max:.6g} m, e.g. past the spiral centre)')
    if (s_head < path.s_min).any():
        raise ChainError(f'head s = {float(np.min(s_head)):.6g} m is before the start of the '
                         f'path (s_min = {path.s_min:.6g} m)')
    return s_head


def _link_behind(path, s_k, d, k=0):
    """
    Arc offsets sigma (m) of the nearest point behind s_k (T,) at chord d, vectorised.

    Sphere tracing from sigma = d proves c < d on [0, sigma_lo] (no root skipped); Newton on
    |P(s_k - sigma) - P(s_k)|^2 = d^2 from sigma_lo finds a root sigma_n, and the Taylor bound
    of ``_nearest_by_tracing`` proves c < d on [sigma_n - delta, sigma_n). When the two cover
    [0, sigma_n) the root is the nearest; otherwise tracing goes on, closer to the root.
    """
    a = path.position(s_k)
    kappa_max = path.max_abs_curvature
    switch = 1e-2 * d
    sigma = np.full_like(s_k, d)
    for _ in range(8):
        for _ in range(2000):
            s_try = s_k - sigma
            if (s_try < path.s_min).any():
                raise ChainError(f'handle {k + 1}: no room behind handle {k} on the path '
                                 f'(s_min = {path.s_min:.6g} m)')
            gap = d - np.linalg.norm(path.position(s_try) - a, axis=-1)
            sigma = sigma + gap
            if float(gap.max()) < switch:
                break
        else:
            raise ChainError(f'handle {k + 1}: the chord to handle {k} never reaches {d} m '
                             '(path folds back on itself)')
        sigma_n, slope = _chord_newton(path, s_k, a, d, sigma.copy())
        with np.errstate(invalid='ignore'):
            if math.isfinite(kappa_max):
                margin = np.minimum(slope / (2.0 * d) / (2.0 / d + kappa_max), 0.5 * d)
            else:
                margin = np.full(sigma.shape, 1e-6 * d)
            good = (np.isfinite(sigma_n) & (slope > 0.0) & (sigma_n >= sigma - 1e-12 * d)
                    & (sigma_n - sigma <= margin))
        if good.all():
            return sigma_n
        switch *= 1e-2
    raise ChainError(f'handle {k + 1}: the chord to handle {k} is not increasing at the root '
                     '(degenerate configuration)')


def _chord_newton(path, s_k, a, d, sigma):
    """Newton on |P(s_k - sigma) - a|^2 = d^2; returns (sigma, g' = d/dsigma of it at sigma)."""
    slope = np.full(sigma.shape, np.nan)
    for _ in range(30):
        s_try = np.maximum(s_k - sigma, path.s_min)
        rel = path.position(s_try) - a
        g = np.einsum('...i,...i->...', rel, rel) - d * d
        slope = -2.0 * np.einsum('...i,...i->...', rel, path.tangent(s_try))
        if not (slope > 0.0).all():
            return np.full(sigma.shape, np.nan), slope
        step = g / slope
        sigma = sigma - step
        if float(np.abs(step).max()) < 1e-15 * (d + float(np.abs(s_k).max())):
            break
    return sigma, slope


@dataclass(frozen=True, eq=False)
class ChainPlacement:
    """
    All handles placed on a path at T head positions; H = n_handles.

    s (H, T) path arc length (m); index (H, T) segment index into ``path.segments``; param
    (H, T) native parameter on that segment (theta in rad on spirals, local arc length in m on
    arcs); positions (H, T, 2) m; tangents (H, T, 2) unit, in the direction of motion.
    """

    s: np.ndarray
    index: np.ndarray
    param: np.ndarray
    positions: np.ndarray
    tangents: np.ndarray


_HALF_PI = 0.5 * math.pi
_MAX_COLUMNS = 1024          # frames solved together by one Newton (memory ~ 25 x H x this)


def _eval(path, idx, p):
    """Return points (m) and d point / d p at native parameters p on segments idx."""
    segs = path.segments
    if len(segs) == 1:
        return segs[0].point_and_dpoint(p)
    point = np.empty(p.shape + (2,))
    deriv = np.empty(p.shape + (2,))
    for i, seg in enumerate(segs):
        mask = idx == i
        if mask.any():
            point[mask], deriv[mask] = seg.point_and_dpoint(p[mask])
    return point, deriv


def _turning(path, idx, p):
    """
    Spread (rad) of the tangent direction over each link's stretch of path, and its limit.

    Returns (turn (H-1, T), limit (H-1, T)): the chord of a link grows monotonically with the
    arc offset up to its rear handle when turn < limit. turn is max - min of the (continuous)
    tangent angle over the stretch, which is monotone on each segment, so only the handles and
    the joints in between matter; an S-shaped stretch (arcs turning opposite ways) spreads less
    than it turns in total. limit is pi on a single arc (a circle's chord grows up to the
    diameter) and pi/2 otherwise (all tangents of the stretch then have positive dot products).
    """
    segs = path.segments
    if len(segs) == 1:
        seg = segs[0]
        ang = seg.tangent_angle(p)
        limit = math.pi if isinstance(seg, ArcSegment) else _HALF_PI
        return np.abs(ang[:-1] - ang[1:]), np.full(ang[:-1].shape, limit)
    ang = np.empty(p.shape)
    for i, seg in enumerate(segs):
        mask = idx == i
        if mask.any():
            ang[mask] = seg.tangent_angle(p[mask])
    front, back = idx[:-1], idx[1:]
    same = front == back
    turn = np.abs(ang[:-1] - ang[1:])
    is_arc = np.array([isinstance(seg, ArcSegment) for seg in segs])
    limit = np.where(same & is_arc[front], math.pi, _HALF_PI)
    cross = ~same
    if cross.any():
        # signed tangent angle change over every segment (inner segments of a stretch are
        # whole, so finite) and the angles at segment starts / ends (joint sides are finite)
        start_ang = np.zeros(len(segs))
        end_ang = np.zeros(len(segs))
        for i, seg in enumerate(segs):
            lo, hi = seg.p_range
            a_start, a_end = (hi, lo) if seg.p_sign < 0 else (lo, hi)
            if math.isfinite(a_start):
                start_ang[i] = float(seg.tangent_angle(np.asarray(a_start)))
            if math.isfinite(a_end):
                end_ang[i] = float(seg.tangent_angle(np.asarray(a_end)))
        full = end_ang - start_ang
        prefix = np.concatenate(([0.0], np.cumsum(full)))
        f_idx, b_idx = front[cross], back[cross]
        # angle relative to the rear handle at each joint of the stretch, then at the front
        first = end_ang[b_idx] - ang[1:][cross]
        top = np.maximum(first, 0.0)
        bottom = np.minimum(first, 0.0)
        for j in range(1, len(segs)):           # joint j = start of segment j
            inside = (b_idx < j) & (j <= f_idx)
            if inside.any():
                at_joint = first + prefix[j] - prefix[np.minimum(b_idx + 1, j)]
                top = np.where(inside, np.maximum(top, at_joint), top)
                bottom = np.where(inside, np.minimum(bottom, at_joint), bottom)
        total = first + prefix[f_idx] - prefix[b_idx + 1] + (ang[:-1][cross] - start_ang[f_idx])
        turn[cross] = np.maximum(top, total) - np.minimum(bottom, total)
    return turn, limit


def _nearest_by_tracing(path, s_front, s_back, d):
    """
    Check by sphere tracing that no root is nearer than s_back (all 1-D, same length).

    The chord c(sigma) is 1-Lipschitz, so sigma <- sigma + (d - c(sigma)) from sigma = d never
    passes a root. Tracing only has to reach sigma* - delta: with c(sigma*) = d, slope
    c'(sigma*) = u . T_{k+1} / d > 0 and |c''| <= 1 / c + kappa_max <= 2 / d + kappa_max =: K
    where c >= d / 2, Taylor gives c < d on [sigma* - delta, sigma*) for
    delta = min(c'(sigma*) / K, d / 2). This skips tracing's slow linear tail near the root.
    """
    target = s_front - s_back
    a = path.position(s_front)
    u = a - path.position(s_back)
    slope = np.einsum('...i,...i->...', u, path.tangent(s_back)) / d
    kappa_max = path.max_abs_curvature
    if math.isfinite(kappa_max):
        margin = np.minimum(np.maximum(slope, 0.0) / (2.0 / d + kappa_max), 0.5 * d)
    else:
        margin = np.zeros(target.shape)
    margin = np.maximum(margin, 1e-7 * (1.0 + d))
    sigma = np.minimum(d, target)
    ok = np.zeros(target.shape, dtype=bool)
    active = slope > 0.0
    for _ in range(400):
        close = active & (target - sigma <= margin)
        ok |= close
        active &= ~close
        if not active.any():
            break
        s_try = s_front[active] - sigma[active]
        gap = d[active] - np.linalg.norm(path.position(s_try) - a[active], axis=-1)
        stuck = gap <= 1e-13 * d[active]
        where = np.flatnonzero(active)
        active[where[stuck]] = False          # a nearer root: not ok
        sigma[where] = np.minimum(sigma[where] + np.maximum(gap, 0.0), target[where])
    return ok


def _place_sequential(path, s0, d, k_offset=0):
    """Place handles link by link (certified nearest roots), vectorised over T; s0 (T,)."""
    out = np.empty((d.size + 1, s0.size))
    out[0] = s0
    for k in range(d.size):
        out[k + 1] = out[k] - _link_behind(path, out[k], float(d[k]), k_offset + k)
    return out


def _gather(tables, idx, single):
    """Per-handle polar coefficients: scalars on a one-segment path, else (H, T) arrays."""
    if single:
        return [float(row[0]) for row in tables]
    return [row[idx] for row in tables]


def _is(value, constant):
    return np.isscalar(value) and value == constant


def _polar_flags(coef):
    """Return which terms of ``_polar_xy`` vanish: (rho0 == 0, centre == 0, omega == 1)."""
    cx, cy, rho0, _, _, omega = coef
    return _is(rho0, 0.0), _is(cx, 0.0) and _is(cy, 0.0), _is(omega, 1.0)


def _polar_xy(coef, p, c, s, out=None, work=None, flags=None):
    """
    Return x, y, dx/dp, dy/dp of X = C + rho (c, s), rho = rho0 + rho1 p (see polar_form).

    ``out`` (4 arrays) and ``work`` (2 arrays) of p's shape may be given to reuse memory: fresh
    half-megabyte temporaries cost more than the arithmetic (page faults after heap trimming).
    """
    cx, cy, rho0, rho1, _, omega = coef
    if out is None:
        out = tuple(np.empty(p.shape) for _ in range(4))
        work = (np.empty(p.shape), np.empty(p.shape))
    no_rho0, no_centre, unit_omega = _polar_flags(coef) if flags is None else flags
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


def _abs_max(a):
    return max(float(a.max()), -float(a.min()))


def _rotate(c, s, da, work=None):
    """
    Rotate (cos a, sin a) in place to (cos, sin) of a + da; no trig for the small Newton steps.

    Taylor terms are dropped once below 1e-17 relative: da^2 / 2 < 5e-17 for |da| < 1e-8,
    da^4 / 24 < 2e-17 for |da| < 1.4e-4, da^6 / 720 < 1.5e-21 for |da| < 1e-3. ``work``: three
    arrays of da's shape to reuse.
    """
    if work is None:
        work = tuple(np.empty(da.shape) for _ in range(3))
    w1, w2, w3 = work
    size = _abs_max(da)
    if size < 1e-8:
        np.multiply(s, da, out=w1)
        np.multiply(c, da, out=w2)
        c -= w1
        s += w2
        return
    if size < 1e-3:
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
    else:
        np.cos(da, out=w1)
        np.sin(da, out=w2)
    np.multiply(c, w2, out=w3)                               # c sin
    c *= w1
    np.multiply(s, w2, out=w2)                               # s sin
    c -= w2
    s *= w1
    s += w3


def _curvature(path, idx, p):
    """Return the signed curvature (1/m) at native parameters p on segments idx."""
    if len(path.segments) == 1:
        return path.segments[0].curvature(p)
    out = np.empty(p.shape)
    for i, seg in enumerate(path.segments):
        mask = idx == i
        if mask.any():
            out[mask] = seg.curvature(p[mask])
    return out


def _write_back(full, part, active, single):
    """Copy the iterating columns part = (p, c, s, idx, coef) into full's columns ``active``."""
    (full_p, full_c, full_s, full_idx, full_coef), (p, c, s, idx, coef) = full, part
    full_p[:, active], full_c[:, active] = p, c
    full_s[:, active], full_idx[:, active] = s, idx
    if not single:
        for row, full_row in zip(coef, full_coef):
            full_row[:, active] = row


def _newton(path, s0, d, max_iter=16):
    """
    Global Newton on the whole chain in native parameters.

    Returns (idx, p, x, y, dx, dy, converged): segment indices and parameters (H, T), points
    and dX/dp at them, and per column (T,) whether its last step was below 1e-8 m (columns
    that diverge or need more than ``max_iter`` steps are left to the caller's fallback). Residuals
    F_k = |X_k - X_{k+1}|^2 - d_k^2 depend on handles k and k+1 only, so the Jacobian is lower
    bidiagonal; with the head fixed the Newton step is the recurrence
    delta_{k+1} = a_k + c_k delta_k, solved at once by cumulative products and sums (c_k is the
    rigid-link speed ratio, so its products stay of order one for a physical chain). Points
    use the polar form of the segments, with cos / sin carried along and rotated by each step,
    so only the starting guess pays for trigonometry.
    """
    single = len(path.segments) == 1
    tables = path.polar_tables()
    lo_tab = np.array([seg.p_range[0] for seg in path.segments])
    hi_tab = np.array([seg.p_range[1] for seg in path.segments])
    # start: arc-length guess, corrected for the sag of each chord (arc ~ d (1 + k^2 d^2 / 24))
    p_sign = np.array([seg.p_sign for seg in path.segments])
    if single:
        p_sign = float(p_sign[0])
    d_col = d[:, None]
    s_guess = s0[None, :] - np.concatenate(([0.0], np.cumsum(d)))[:, None]
    if math.isfinite(path.s_min):
        s_guess = np.maximum(s_guess, path.s_min)
    idx, p = path.locate(s_guess, rough=True)
    p[0] = path.locate(s0)[1]
    coef = _gather(tables, idx, single)
    # sag: a chord d on a circle of curvature k spans the arc (2 / k) asin(k d / 2); k is taken
    # as the mean of both ends, which leaves errors of order d^3 k dk/ds
    kappa = _curvature(path, idx, p)
    k_mid = 0.5 * np.abs(kappa[:-1] + kappa[1:])
    kd2 = (k_mid * d_col) ** 2
    if float(np.max(kd2)) < 0.25:
        # series of (2 / k) asin(k d / 2) - d, next term 5 (kd)^6 d / 7168 < 3e-6 d
        extra = np.cumsum(d_col * kd2 * ((1.0 / 24.0) + kd2 * (3.0 / 640.0)), axis=0)
    else:
        with np.errstate(invalid='ignore', divide='ignore'):
            arc = np.where(kd2 < 1e-8, d_col,
                           2.0 * np.arcsin(np.minimum(0.5 * k_mid * d_col, 1.0)) / k_mid)
        extra = np.cumsum(arc - d_col, axis=0)
    rho = coef[2] + coef[3] * p[1:] if single else coef[2][1:] + coef[3][1:] * p[1:]
    omega = coef[5] if single else coef[5][1:]
    rho1 = coef[3] if single else coef[3][1:]
    du_dp = np.sqrt(rho1 * rho1 + (omega * rho) ** 2) * (p_sign if single else p_sign[idx[1:]])
    p[1:] -= extra / du_dp
    a = coef[4] + coef[5] * p
    c = np.cos(a)
    s = np.sin(a)
    d2 = d_col * d_col
    n_cols = p.shape[1]
    converged = np.zeros(n_cols, dtype=bool)
    failed = np.zeros(n_cols, dtype=bool)
    min_link = float(d.min())
    scale = None
    flags = _polar_flags(coef)
    unit_omega = single and coef[5] == 1.0
    # the full arrays; the loop works on the columns still iterating (``active``), compacted
    # once enough have converged so the hard frames do not drag the whole table along
    full_p, full_c, full_s, full_idx, full_coef = p, c, s, idx, coef
    active = np.arange(n_cols)
    buffers = None
    for _ in range(max_iter):
        if buffers is None:
            shape = p.shape
            link_shape = (shape[0] - 1, shape[1])
            out4 = tuple(np.empty(shape) for _ in range(4))
            work2 = (np.empty(shape), np.empty(shape))
            ux, uy, f, front, back, prod, w = (np.empty(link_shape) for _ in range(7))
            rot_work = (ux, uy, f)          # free again once the step is known
            omega = coef[5] if single else coef[5][1:]
            buffers = True
        x, y, dx, dy = _polar_xy(coef, p, c, s, out4, work2, flags)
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
        if scale is None:       # |dX/dp| (m per unit p) to express steps in metres
            scale = math.sqrt(float(np.max(dx * dx + dy * dy)))
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            front /= back
            np.cumprod(front, axis=0, out=prod)
            back *= prod
            back *= 2.0
            f /= back
            delta = np.cumsum(f, axis=0, out=w)
            delta *= prod
        col_step = np.maximum(delta.max(axis=0), -delta.min(axis=0)) * scale
        if float(col_step.max()) > 0.25 * min_link:
            # a link nearly perpendicular to the path at its rear handle makes the linear step
            # blow up: limit every handle's move to a quarter of its link (then iterate again)
            with np.errstate(invalid='ignore', divide='ignore'):
                limit = (0.25 * d_col) / np.sqrt(dx[1:] * dx[1:] + dy[1:] * dy[1:])
            np.clip(delta, -limit, limit, out=delta)
        finite = np.isfinite(col_step)
        if not finite.all():
            failed[active[~finite]] = True
            delta[:, ~finite] = 0.0         # freeze diverged columns, the fallback redoes them
            col_step[~finite] = 0.0
        p[1:] += delta
        if not unit_omega:
            delta *= omega
        _rotate(c[1:], s[1:], delta, rot_work)
        if single:
            lo, hi = lo_tab[0], hi_tab[0]
            out = None
            if float(p.min()) < lo or float(p.max()) > hi:
                out = (p < lo) | (p > hi)
        else:
            out = (p < lo_tab[idx]) | (p > hi_tab[idx])
            if not out.any():
                out = None
        if out is not None:
            # moved onto another segment: place those handles afresh there (rare)
            s_out = np.clip(path.s_of(idx[out], p[out]), path.s_min, path.s_max)
            new_idx, new_p = path.locate(s_out)
            idx[out] = new_idx
            p[out] = new_p
            if not single:
                for row, tab in zip(coef, tables):
                    row[out] = tab[new_idx]
            a_out = tables[4][new_idx] + tables[5][new_idx] * new_p
            c[out] = np.cos(a_out)
            s[out] = np.sin(a_out)
        # Newton is quadratic here (error after a step ~ step^2 * curvature scale), so after a
        # step below 1e-8 m the remaining error is ~1e-16 m: machine precision
        done = (col_step < 1e-8) | failed[active]
        converged[active] = done & ~failed[active]
        if done.all():
            break
        if done.sum() > 0.3 * done.size:
            # write the iterating columns back, then keep only those not done
            if p is not full_p:
                _write_back((full_p, full_c, full_s, full_idx, full_coef),
                            (p, c, s, idx, coef), active, single)
            keep = ~done
            active = active[keep]
            p, c, s, idx = p[:, keep], c[:, keep], s[:, keep], idx[:, keep]
            if not single:
                coef = [row[:, keep] for row in coef]
            buffers = None
    if p is not full_p:
        _write_back((full_p, full_c, full_s, full_idx, full_coef), (p, c, s, idx, coef),
                    active, single)
    p, c, s, idx, coef = full_p, full_c, full_s, full_idx, full_coef
    if buffers is None or out4[0].shape != p.shape:
        out4 = tuple(np.empty(p.shape) for _ in range(4))
        work2 = (np.empty(p.shape), np.empty(p.shape))
    x, y, dx, dy = _polar_xy(coef, p, c, s, out4, work2, flags)
    return idx, p, x, y, dx, dy, converged


def _place(path, s0, d, k_offset=0, depth=0):
    """
    Return (s, idx, p, x, y, dx, dy) for handles k_offset ... placed behind s0 (T,).

    Global Newton for all columns, then every link of the converged columns is checked. A
    column whose link k fails (or whose Newton did not converge: k = 0) keeps its verified
    links before k, gets link k placed by the certified link-by-link solver, and the rest of
    the chain behind it is solved again the same way (recursively, a few levels deep, then
    link by link to the end).
    """
    idx, p, px, py, dpx, dpy, converged = _newton(path, s0, d)
    single = len(path.segments) == 1
    signs = np.array([seg.p_sign for seg in path.segments])
    with np.errstate(invalid='ignore'):
        s = path.s_of(idx, p)
    s[0] = s0
    ok = np.zeros((d.size, s0.size), dtype=bool)
    if converged.any():
        d_col = d[:, None]
        ux = px[:-1] - px[1:]
        uy = py[:-1] - py[1:]
        # |chord - d| = |chord^2 - d^2| / (chord + d) <= 1e-10 (1 + d)
        f = ux * ux
        f += uy * uy
        f -= d_col * d_col
        ok = np.abs(f) <= (2e-10 * d_col) * (1.0 + d_col)
        # the chord grows with the arc offset at the rear handle: u . T_{k+1} > 0
        back = ux * dpx[1:]
        back += uy * dpy[1:]
        if single:
            ok &= (back > 0.0) if signs[0] > 0 else (back < 0.0)
        else:
            ok &= signs[idx[1:]] * back > 0.0
        ok &= s[1:] < s[:-1]
        ok &= converged
        with np.errstate(invalid='ignore'):
            turn, limit = _turning(path, idx, p)
        unsure = ok & ~(turn < limit - 1e-12)
        if unsure.any():
            k, j = np.nonzero(unsure)
            ok[k, j] = _nearest_by_tracing(path, s[k, j], s[k + 1, j], d[k])
    good = ok.all(axis=0)
    if not good.all():
        # first failing link of each bad column (all links unverified if Newton diverged)
        first = np.where(converged, np.argmin(ok, axis=0), 0)
        for k0 in np.unique(first[~good]):
            cols = np.flatnonzero(~good & (first == k0))
            s_front = s[k0, cols]
            s_next = s_front - _link_behind(path, s_front, float(d[k0]), k_offset + k0)
            s[k0 + 1, cols] = s_next
            if k0 + 1 < d.size:
                if depth < 12:
                    rest = _place(path, s_next, d[k0 + 1:], k_offset + k0 + 1, depth + 1)[0]
                else:
                    rest = _place_sequential(path, s_next, d[k0 + 1:], k_offset + k0 + 1)
                s[k0 + 1:, cols] = rest
            sub = s[:, cols]
            idx[:, cols], p[:, cols] = path.locate(sub)
            pts, der = _eval(path, idx[:, cols], p[:, cols])
            px[:, cols], py[:, cols] = pts[..., 0], pts[..., 1]
            dpx[:, cols], dpy[:, cols] = der[..., 0], der[..., 1]
    return s, idx, p, px, py, dpx, dpy


def place_chain(path, s_head, link_lengths) -> ChainPlacement:
    """
    Place all handles behind the head; s_head scalar or (T,) gives arrays with T columns.

    Fast path: global Newton (see ``_newton``), then every link is checked: chord equal to the
    link length, chord increasing at the rear handle, and the nearest-root certificate (tangent
    turning below the limit of ``_turning``, otherwise sphere tracing). A failing link is placed
    by the link-by-link solver (``_link_behind``, which raises ChainError when impossible) and
    the chain behind it solved again (see ``_place``).
    """
    d = _check_links(link_lengths)
    s0 = np.atleast_1d(_check_head(path, s_head)).astype(float)
    if s0.size == 0:
        empty = np.empty((d.size + 1, 0))
        return ChainPlacement(s=empty, index=np.zeros(empty.shape, dtype=np.intp),
                              param=empty.copy(), positions=np.empty(empty.shape + (2,)),
                              tangents=np.empty(empty.shape + (2,)))
    if s0.size <= _MAX_COLUMNS:
        s, idx, p, px, py, dpx, dpy = _place(path, s0, d)
    else:
        # bounded working memory (~25 arrays of H x columns) for long time windows
        parts = [_place(path, s0[i:i + _MAX_COLUMNS], d)
                 for i in range(0, s0.size, _MAX_COLUMNS)]
        s, idx, p, px, py, dpx, dpy = (np.concatenate(arrays, axis=1) for arrays in zip(*parts))
    signs = np.array([seg.p_sign for seg in path.segments])
    inv = 1.0 / np.sqrt(dpx * dpx + dpy * dpy)
    if len(path.segments) == 1:
        if signs[0] < 0:
            inv = -inv
    else:
        inv *= signs[idx]
    tangents = np.stack((dpx * inv, dpy * inv), axis=-1)
    return ChainPlacement(s=s, index=idx, param=p, positions=np.stack((px, py), axis=-1),
                          tangents=tangents)


def solve_chain(path, s_head, link_lengths) -> np.ndarray:
    """
    Arc lengths s (m) of all handles, shape (n_handles, T) for s_head of shape (T,).

    n_handles = len(link_lengths) + 1; row 0 is s_head. A scalar s_head gives shape
    (n_handles,). Raises ChainError when the head is outside the path or a handle cannot be
    placed behind its predecessor, ValueError for bad arguments. See ``place_chain``.
    """
    scalar = np.ndim(s_head) == 0
    s = place_chain(path, s_head, link_lengths).s
    return s[:, 0] if scalar else s


def solve_chain_sequential(path, s_head, link_lengths) -> np.ndarray:
    """Return the same as ``solve_chain``, placing links one by one (slow, reference)."""
    d = _check_links(link_lengths)
    s_head = _check_head(path, s_head)
    out = _place_sequential(path, np.atleast_1d(s_head).astype(float), d)
    return out[:, 0] if s_head.ndim == 0 else out


def speeds_from_placement(placement: ChainPlacement, head_speed) -> np.ndarray:
    """Signed handle speeds (m/s), (H, T), of a ``ChainPlacement`` (see ``handle_speeds``)."""
    return _speeds(placement.positions, placement.tangents, head_speed)


def _speeds(p, t, head_speed):
    return _speeds_and_links(p, t, head_speed)[0]


def _speeds_and_links(p, t, head_speed):
    """Return (signed speeds (H, ...), link vectors u = P_k - P_{k+1} (H-1, ..., 2))."""
    v0 = np.asarray(head_speed, dtype=float)
    if not np.isfinite(v0).all():
        raise ValueError('head_speed must be finite')
    u = p[:-1] - p[1:]
    ux, uy = u[..., 0], u[..., 1]
    front = t[:-1, ..., 0] * ux
    front += t[:-1, ..., 1] * uy
    back = t[1:, ..., 0] * ux
    back += t[1:, ..., 1] * uy
    if not (back > 0.0).all():
        raise ChainError('a link does not point forward along the path at its rear handle '
                         '(u . T <= 0): speed undefined')
    v = np.empty(p.shape[:-1])
    v[0] = 1.0
    np.divide(front, back, out=front)
    np.cumprod(front, axis=0, out=v[1:])
    v *= v0
    return v, u


def handle_speeds(path, s, head_speed) -> np.ndarray:
    """
    Signed speeds (m/s) of the handles along the path tangent, same shape as s ((H,) or (H, T)).

    From the rigid links: d/dt |P_k - P_{k+1}|^2 = 0 gives v_k (T_k . u) = v_{k+1} (T_{k+1} . u)
    with u = P_k - P_{k+1}, so v_{k+1} = v_k (T_k . u) / (T_{k+1} . u); v_0 = head_speed
    (scalar or (T,)). Exact: no finite differences.
    """
    s = np.asarray(s, dtype=float)
    if s.ndim not in (1, 2) or s.shape[0] < 2:
        raise ValueError('s must have shape (H,) or (H, T) with H >= 2')
    return _speeds(path.position(s), path.tangent(s), head_speed)
