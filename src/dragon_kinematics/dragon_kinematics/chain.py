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
segments' native parameters (``_chain_newton``); each link then checked (chord, c' > 0 at the
rear handle, the certificate of ``_nearest_root``). A frame with a failing link keeps its
verified links, places the failing one by the certified link-by-link solver (``_link_solver``:
sphere tracing, then Newton) and solves the chain behind it again. ChainError
(``errors``) when a chain cannot be placed. Speeds of placed handles: ``velocities``.
"""
from dataclasses import dataclass

import numpy as np

from ._chain_newton import chain_newton
from ._link_solver import link_behind, place_sequential
from ._nearest_root import nearest_by_tracing, tangent_spread
from .errors import ChainError
from .interrupt import checkpoint

__all__ = ['ChainError', 'ChainPlacement', 'place_chain', 'solve_chain']

_MAX_COLUMNS = 1024          # frames solved together by one Newton (memory ~ 25 x H x this)
_MAX_DEPTH = 12              # nested re-solves behind failing links, then link by link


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


@dataclass(frozen=True, eq=False)
class ChainPlacement:
    """
    All handles placed on a path at T head positions; H = n_handles.

    s (H, T) path arc length (m); index (H, T) segment index into ``path.segments``; param
    (H, T) native parameter on that segment (theta in rad on spirals, local arc length in m on
    arcs); positions (H, T, 2) m; tangents (H, T, 2) unit, in the direction of motion.

    On a circle of radius 5 m a 3 m chord spans the arc 2 R asin(d / 2R) = 10 asin 0.3, so
    with the head at the end of a half circle, (-5, 0), handle 1 is at
    (-5 cos 2a, 5 sin 2a) = (-4.1, 3 sqrt 0.91), sin a = 0.3:

    >>> import math
    >>> from dragon_kinematics.paths import ArcPiece, PiecewisePath
    >>> half_circle = PiecewisePath([ArcPiece((0.0, 0.0), 5.0, 0.0, math.pi)])
    >>> placed = place_chain(half_circle, 5.0 * math.pi, [3.0])
    >>> placed.s.shape, bool(abs(placed.s[0, 0] - placed.s[1, 0] - 10.0 * math.asin(0.3)) < 1e-12)
    ((2, 1), True)
    >>> placed.positions[1, 0].round(9).tolist(), round(3.0 * math.sqrt(0.91), 9)
    ([-4.1, 2.861817604], 2.861817604)
    >>> placed.tangents[0, 0].round(12) + 0.0      # counter-clockwise at (-5, 0): downwards
    array([ 0., -1.])
    """

    s: np.ndarray
    index: np.ndarray
    param: np.ndarray
    positions: np.ndarray
    tangents: np.ndarray


def _verified_links(path, placed, d, converged):
    """
    Return which links (L, T) are certified: chord, orientation and the nearest root.

    ``placed`` = (s, idx, p, px, py, dpx, dpy) of the Newton's answer.
    """
    s, idx, p, px, py, dpx, dpy = placed
    if not converged.any():
        return np.zeros((d.size, s.shape[1]), dtype=bool)
    signs = path.native_tables.sign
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
    if path.n_segments == 1:
        ok &= (back > 0.0) if signs[0] > 0 else (back < 0.0)
    else:
        ok &= signs[idx[1:]] * back > 0.0
    ok &= s[1:] < s[:-1]
    ok &= converged
    with np.errstate(invalid='ignore'):
        turn, limit = tangent_spread(path, idx, p)
    unsure = ok & ~(turn < limit - 1e-12)
    if unsure.any():
        k, j = np.nonzero(unsure)
        ok[k, j] = nearest_by_tracing(path, s[k, j], s[k + 1, j], d[k])
    return ok


def _repair(path, placed, d, ok, converged, k_offset, depth):
    """
    Re-place, in ``placed``, the columns whose link ``ok`` failed (in place).

    Each bad column keeps its verified links before the first failing one k (all links are
    unverified where Newton diverged: k = 0), gets link k from the link-by-link solver and the
    chain behind it solved again by ``_place`` (``_MAX_DEPTH`` levels, then link by link).
    """
    s, idx, p, px, py, dpx, dpy = placed
    good = ok.all(axis=0)
    first = np.where(converged, np.argmin(ok, axis=0), 0)
    for k0 in np.unique(first[~good]):
        checkpoint()
        cols = np.flatnonzero(~good & (first == k0))
        s_front = s[k0, cols]
        s_next = s_front - link_behind(path, s_front, float(d[k0]), k_offset + k0)
        s[k0 + 1, cols] = s_next
        if k0 + 1 < d.size:
            if depth < _MAX_DEPTH:
                rest = _place(path, s_next, d[k0 + 1:], k_offset + k0 + 1, depth + 1)[0]
            else:
                rest = place_sequential(path, s_next, d[k0 + 1:], k_offset + k0 + 1)
            s[k0 + 1:, cols] = rest
        idx[:, cols], p[:, cols] = path.locate(s[:, cols])
        pts, der = path.points_at(idx[:, cols], p[:, cols])
        px[:, cols], py[:, cols] = pts[..., 0], pts[..., 1]
        dpx[:, cols], dpy[:, cols] = der[..., 0], der[..., 1]


def _place(path, s0, d, k_offset=0, depth=0):
    """
    Return (s, idx, p, x, y, dx, dy) for handles k_offset ... placed behind s0 (T,).

    Global Newton for all columns, then every link of the converged columns is checked and the
    columns with a failing link are repaired (``_repair``).
    """
    idx, p, px, py, dpx, dpy, converged = chain_newton(path, s0, d)
    with np.errstate(invalid='ignore'):
        s = path.s_of(idx, p)
    s[0] = s0
    placed = (s, idx, p, px, py, dpx, dpy)
    ok = _verified_links(path, placed, d, converged)
    if not ok.all():
        _repair(path, placed, d, ok, converged, k_offset, depth)
    return placed


def _empty_placement(n_handles):
    empty = np.empty((n_handles, 0))
    return ChainPlacement(s=empty, index=np.zeros(empty.shape, dtype=np.intp),
                          param=empty.copy(), positions=np.empty(empty.shape + (2,)),
                          tangents=np.empty(empty.shape + (2,)))


def place_chain(path, s_head, link_lengths) -> ChainPlacement:
    """
    Place all handles behind the head on ``path``.

    Fast path: global Newton (``_chain_newton``), then every link is checked: chord equal to
    the link length, chord increasing at the rear handle, and the nearest-root certificate
    (``_nearest_root``: tangent spread below its limit, otherwise sphere tracing). A failing
    link is placed by the link-by-link solver (``_link_solver``) and the chain behind it solved
    again.

    Parameters
    ----------
    path : dragon_kinematics.paths.PiecewisePath
        The path, arc length s (m) increasing in the direction of motion.
    s_head : float or array_like, shape (T,)
        Arc length (m) of the head's front handle (handle 0) in each of T frames.
    link_lengths : array_like, shape (L,)
        Distance (m) from handle k to handle k + 1 (``BenchGeometry.link_lengths()``).

    Returns
    -------
    ChainPlacement
        The L + 1 handles in T columns (one column for a scalar ``s_head``).

    Raises
    ------
    ValueError
        Link lengths not finite and positive, ``s_head`` not finite or not 0-D / 1-D.
    ChainError
        The head lies outside the path, or a handle has no certified place behind the one in
        front of it (no room left on the path, a chord that never reaches its length).

    Examples
    --------
    The contest's head bench and two body benches at the start of the coil-in: the head on
    ring 16 at r = 16 * 0.55 m = 8.8 m, each handle exactly one link behind the one in front.

    >>> import numpy as np
    >>> from dragon_kinematics import contest
    >>> from dragon_kinematics.paths import coil_in_path
    >>> path = coil_in_path(contest.COIL_IN_PITCH_M, contest.COIL_IN_THETA0_RAD)
    >>> placement = place_chain(path, 0.0, [2.86, 1.65, 1.65])
    >>> placement.positions.shape
    (4, 1, 2)
    >>> np.round(placement.positions[0, 0], 9) + 0.0
    array([8.8, 0. ])
    >>> np.round(np.linalg.norm(np.diff(placement.positions[:, 0], axis=0), axis=-1), 12)
    array([2.86, 1.65, 1.65])

    """
    d = _check_links(link_lengths)
    s0 = np.atleast_1d(_check_head(path, s_head)).astype(float)
    if s0.size == 0:
        return _empty_placement(d.size + 1)
    if s0.size <= _MAX_COLUMNS:
        s, idx, p, px, py, dpx, dpy = _place(path, s0, d)
    else:
        # bounded working memory (~25 arrays of H x columns) for long time windows; a stop
        # requested meanwhile (dragon_kinematics.interrupt) is honoured between the chunks
        parts = []
        for i in range(0, s0.size, _MAX_COLUMNS):
            checkpoint()
            parts.append(_place(path, s0[i:i + _MAX_COLUMNS], d))
        s, idx, p, px, py, dpx, dpy = (np.concatenate(arrays, axis=1) for arrays in zip(*parts))
    signs = path.native_tables.sign
    inv = 1.0 / np.sqrt(dpx * dpx + dpy * dpy)
    if path.n_segments == 1:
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

    Links of 3 m on a circle of radius 5 m: each handle 10 asin 0.3 m of arc behind the one in
    front (2 R asin(d / 2R)).

    >>> import math
    >>> from dragon_kinematics.paths import ArcPiece, PiecewisePath
    >>> circle = PiecewisePath([ArcPiece((1.0, 2.0), 5.0, 0.0, 2.0 * math.pi)])
    >>> s = solve_chain(circle, 30.0, [3.0, 3.0, 3.0])
    >>> s.shape, bool(np.allclose(np.diff(s), -10.0 * math.asin(0.3), rtol=0, atol=1e-12))
    ((4,), True)
    """
    scalar = np.ndim(s_head) == 0
    s = place_chain(path, s_head, link_lengths).s
    return s[:, 0] if scalar else s
