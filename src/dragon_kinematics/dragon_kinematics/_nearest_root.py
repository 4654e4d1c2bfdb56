"""
The certificate that a placed link's rear handle is the NEAREST point behind at its chord.

With c(sigma) = |P(s_k - sigma) - P(s_k)| the chord at arc offset sigma behind handle k, a root
sigma* of c = d is the nearest and simple when c increases on (0, sigma*]. Two proofs:

* ``tangent_spread``: c increases while every pair of tangents over the stretch has a positive
  dot product, i.e. while the tangent direction spreads by less than pi/2 (on a single arc, by
  less than pi: a circle's chord grows up to the diameter). Cheap, and enough for the contest's
  spirals beyond ~2 link lengths from the centre.
* ``nearest_by_tracing``: otherwise sphere tracing towards sigma* (c is 1-Lipschitz, so the step
  sigma <- sigma + (d - c) never passes a root), finished by a Taylor bound near the root.

Lengths m, angles rad; arrays (H, T) for handles by frames, (H - 1, T) per link.
"""

import math

import numpy as np

__all__ = ['nearest_by_tracing', 'tangent_spread']

_HALF_PI = 0.5 * math.pi


def tangent_spread(path, idx, p):
    """
    Spread (rad) of the tangent direction over each link's stretch of path, and its limit.

    idx, p (H, T): segment indices and native parameters of the handles. Returns
    (turn (H-1, T), limit (H-1, T)): the chord of a link grows monotonically with the arc offset
    up to its rear handle when turn < limit. turn is max - min of the (continuous) tangent angle
    over the stretch, which is monotone on each segment, so only the handles and the joints in
    between matter; an S-shaped stretch (arcs turning opposite ways) spreads less than it turns
    in total. limit is pi on a single arc and pi/2 otherwise.
    """
    tables = path.native_tables
    ang = path.tangent_angle_at(idx, p)
    if path.n_segments == 1:
        limit = math.pi if tables.is_arc[0] else _HALF_PI
        return np.abs(ang[:-1] - ang[1:]), np.full(ang[:-1].shape, limit)
    front, back = idx[:-1], idx[1:]
    same = front == back
    turn = np.abs(ang[:-1] - ang[1:])
    limit = np.where(same & tables.is_arc[front], math.pi, _HALF_PI)
    cross = ~same
    if cross.any():
        turn[cross] = _spread_across_joints(tables, front[cross], back[cross], ang[:-1][cross],
                                            ang[1:][cross])
    return turn, limit


def _spread_across_joints(tables, f_idx, b_idx, ang_front, ang_back):
    """
    Tangent spread (rad) of stretches from a rear handle on segment b_idx to a front f_idx.

    Inner segments of a stretch are whole, so their signed turning (end minus start angle) is
    finite, and so are the angles on both sides of every joint.
    """
    start_ang, end_ang = tables.start_angle, tables.end_angle
    n_segments = start_ang.size
    prefix = np.concatenate(([0.0], np.cumsum(end_ang - start_ang)))
    # angle relative to the rear handle at each joint of the stretch, then at the front
    first = end_ang[b_idx] - ang_back
    top = np.maximum(first, 0.0)
    bottom = np.minimum(first, 0.0)
    for j in range(1, n_segments):           # joint j = start of segment j
        inside = (b_idx < j) & (j <= f_idx)
        if inside.any():
            at_joint = first + prefix[j] - prefix[np.minimum(b_idx + 1, j)]
            top = np.where(inside, np.maximum(top, at_joint), top)
            bottom = np.where(inside, np.minimum(bottom, at_joint), bottom)
    total = first + prefix[f_idx] - prefix[b_idx + 1] + (ang_front - start_ang[f_idx])
    return np.maximum(top, total) - np.minimum(bottom, total)


def nearest_by_tracing(path, s_front, s_back, d):
    """
    Check by sphere tracing that no root is nearer than s_back (all 1-D, same length).

    s_front, s_back (N,) m: the link's handles; d (N,) m: its lengths. Returns (N,) bool.
    Tracing only has to reach sigma* - delta: with c(sigma*) = d, slope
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
