"""
The certified walk back along a route: the first point behind a handle at a given chord.

Lengths m. Design notes: docs/kinematics.md#walk. A 3 m chord back from the end of a half
circle of radius 5 m spans the arc 10 asin 0.3:

>>> from dragon_kinematics.route import ArcSpec, Route
>>> arc = Route.from_pieces([ArcSpec((0.0, 0.0), 5.0, 0.0, math.pi)])
>>> s = walk_back(arc, np.array([5.0 * math.pi]), np.array([[-5.0, 0.0]]), 3.0)
>>> bool(abs(s[0] - (5.0 * math.pi - 10.0 * math.asin(0.3))) < 1e-12)
True
"""

import math

import numpy as np

from .arguments import ChainError
from .interrupt import checkpoint
from .pieces import ARC, LINE, SPIRAL

__all__ = []

#: Relative gap d - c below which the current point is taken as the root (round-off level).
_AT_ROOT = 1e-13
#: Walk steps before giving up on a query (a path winding inside the circle for that long).
MAX_STEPS = 20000


def _line_step(route, row, s, a, d):
    """Lines: (root s or NaN, next s to walk from or NaN) for queries on line rows."""
    origin = np.stack((route.polar[0][row], route.polar[1][row]), axis=-1)
    direction = np.stack((route._cos0[row], route._sin0[row]), axis=-1)
    w = origin - a
    b = np.einsum('ij,ij->i', w, direction)
    w2 = np.einsum('ij,ij->i', w, w)
    c = w2 - d * d
    ext = row == 0
    crosses = ext | (c >= 0.0)
    h = np.sqrt(np.maximum(b * b - c, 0.0))
    with np.errstate(divide='ignore', invalid='ignore'):
        t_minus = np.where(b >= 0.0, -b - h, c / (h - b))
    t_here = s - route._s_ref[row]
    root = np.where(crosses, route._s_ref[row] + np.minimum(t_minus, t_here), np.nan)
    # not crossing: the start vertex V is inside; step past it by d - |V - A| (safe)
    nxt = np.where(crosses, np.nan, route._s_start[row] - (d - np.sqrt(w2)))
    return root, nxt


def _arc_step(route, row, s, a, d):
    """Arcs: (root s or NaN, next s or NaN) by circle-circle intersection on the portion."""
    centre = np.stack((route.polar[0][row], route.polar[1][row]), axis=-1)
    radius, a0, rate = route.polar[2][row], route.polar[4][row], route.polar[5][row]
    s0 = route._s_start[row]
    w = a - centre
    dist = np.hypot(w[:, 0], w[:, 1])
    psi = np.arctan2(w[:, 1], w[:, 0])
    with np.errstate(divide='ignore', invalid='ignore'):
        cos_gap = (radius * radius + dist * dist - d * d) / (2.0 * radius * dist)
    ok = (dist > 0.0) & (np.abs(cos_gap) <= 1.0)
    spread = np.arccos(np.clip(cos_gap, -1.0, 1.0))
    u_here = s - s0
    period = 2.0 * math.pi * radius
    best = np.full(s.shape, -np.inf)
    for phi in (psi + spread, psi - spread):
        u = np.mod(np.sign(rate) * (phi - a0), 2.0 * math.pi) * radius
        for cand in (u, u + period):
            fits = ok & (cand <= u_here) & (cand >= 0.0)
            best = np.where(fits, np.maximum(best, cand), best)
    found = np.isfinite(best)
    root = np.where(found, s0 + best, np.nan)
    if found.any():
        root[found] = _polish(route, row[found], root[found], a[found], d[found], s0[found],
                              s[found])
    start = centre + radius[:, None] * np.stack((np.cos(a0), np.sin(a0)), axis=-1)
    gap = d - np.hypot(*(start - a).T)
    # no root on the portion: it is inside, start vertex included (a root there by round-off
    # when the gap is not positive)
    root = np.where(~found & (gap <= _AT_ROOT * (1.0 + d)), s0, root)
    nxt = np.where(np.isnan(root), s0 - gap, np.nan)
    return root, nxt


def _polish(route, row, s, a, d, lo, hi, steps=2):
    """Newton on |P(s) - a|^2 = d^2 within [lo, hi] (s on the given rows), a few steps."""
    for _ in range(steps):
        _, p, t = route.evaluate(s, row)
        rel = p - a
        f = np.einsum('ij,ij->i', rel, rel) - d * d
        slope = 2.0 * np.einsum('ij,ij->i', rel, t)
        with np.errstate(divide='ignore', invalid='ignore'):
            new = s - f / slope
        good = np.isfinite(new) & (slope > 0.0)
        s = np.where(good, np.clip(new, lo, hi), s)
    return s


def _spiral_finish(route, row, s, a, d):
    """Spirals near the root: Newton's root if the Taylor margin certifies it, else NaN."""
    s_n = _polish(route, row, s, a, d, -np.inf, s, steps=4)
    _, p, t = route.evaluate(s_n, row)
    rel = p - a
    slope = np.einsum('ij,ij->i', rel, t) / d          # c'(sigma) at the Newton root
    chord = np.hypot(rel[:, 0], rel[:, 1])
    margin = np.minimum(np.maximum(slope, 0.0) / (2.0 / d + route._kappa_max[row]), 0.5 * d)
    good = ((np.abs(chord - d) <= 1e-12 * (1.0 + d)) & (slope > 0.0)
            & (s - s_n <= margin) & (route.locate(s_n) == row))
    return np.where(good, s_n, np.nan)


def _step(route, s, a, d):
    """One walk step for every query: (root s or NaN, next s or NaN)."""
    row, p, _ = route.evaluate(s)
    gap = d - np.hypot(p[:, 0] - a[:, 0], p[:, 1] - a[:, 1])
    root = np.where(gap <= _AT_ROOT * (1.0 + d), s, np.nan)
    nxt = np.full(s.shape, np.nan)
    todo = np.isnan(root)
    kind = route._kind[row]
    for code, solver in ((LINE, _line_step), (ARC, _arc_step)):
        mask = todo & (kind == code)
        if mask.any():
            root[mask], nxt[mask] = solver(route, row[mask], s[mask], a[mask], d[mask])
    mask = todo & (kind == SPIRAL)
    if mask.any():
        near = mask & (gap <= 1e-9 * d)
        if near.any():
            root[near] = _spiral_finish(route, row[near], s[near], a[near], d[near])
        tracing = mask & np.isnan(root)
        nxt[tracing] = s[tracing] - gap[tracing]
    return root, nxt


def walk_back(route, s_front, front, d, k=0, cols=None):
    """
    Return s (M,) of the first point behind each s_front (M,) at chord d (m, scalar or (M,)).

    front (M, 2): the front handles' points; ``k`` (front handle) and ``cols`` (time indices) name
    a query that finds no point within ``MAX_STEPS`` steps in its ChainError.
    """
    d = np.broadcast_to(np.asarray(d, dtype=float), s_front.shape)
    out = np.full(s_front.shape, np.nan)
    live = np.arange(s_front.size)
    s = s_front - d
    for step in range(MAX_STEPS):
        if step % 64 == 63:
            checkpoint()
        root, nxt = _step(route, s, front[live], d[live])
        done = ~np.isnan(root)
        out[live[done]] = root[done]
        live, s = live[~done], nxt[~done]
        if not live.size:
            return out
    i = int(live[0])
    j = i if cols is None else int(cols[i])
    k = int(np.broadcast_to(k, s_front.shape)[i])
    raise ChainError(f'at time index {j} handle {k + 1}: no point {d[i]:g} m from handle {k} '
                     f'found behind it within {MAX_STEPS} steps (the path winds inside that '
                     'circle)')
