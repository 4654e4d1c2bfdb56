"""
The chain on a route: every handle the first point met walking back from the one in front.

Lengths m, speeds m/s. Design notes: docs/kinematics.md#chain
"""

from dataclasses import dataclass
import math

import numpy as np

from .arguments import ChainError
from .chain_newton import chain_newton
from .interrupt import checkpoint
from .pieces import ARC
from .route import piece_of_row
from .walk import walk_back

__all__ = ['ChainError', 'place_chain']

_MAX_COLUMNS = 1024          # frames solved together by one Newton (memory ~ 25 x H x this)
#: Largest turning (rad) of a link's stretch of path the certificate accepts: a right angle
#: (with the round-off of a right-angle corner); on one arc, half a turn.
TURN_LIMIT = 0.5 * math.pi + 1e-12
_ARC_LIMIT = math.pi - 1e-12


def check_links(links):
    """Return the link lengths (m) as a 1-D float array; ValueError unless finite, > 0."""
    d = np.asarray(links, dtype=float)
    if d.ndim != 1 or d.size < 1:
        raise ValueError('link_lengths must be a non-empty 1-D array')
    if not np.isfinite(d).all() or (d <= 0.0).any():
        raise ValueError('link_lengths must be finite and positive')
    return d


def _check_head(route, s_head):
    s_head = np.asarray(s_head, dtype=float)
    if s_head.ndim > 1:
        raise ValueError('s_head must be a scalar or a 1-D array (T,)')
    if not np.isfinite(s_head).all():
        raise ValueError('s_head must be finite')
    if s_head.size and float(s_head.max()) > route.s_max:
        raise ChainError(f'head s = {float(s_head.max()):.6g} m is beyond the end of the path '
                         f'(s_max = {route.s_max:.6g} m)')
    return np.atleast_1d(s_head).astype(float)


@dataclass(frozen=True, eq=False)
class ChainPlacement:
    """
    All handles placed on a route at T head positions; H = n_handles.

    s (H, T) arc length (m); row (H, T) the route's internal row (0: the extension) and param
    (H, T) the native parameter there (theta rad on spirals, else local arc length m); positions
    (H, T, 2) m; tangents (H, T, 2) unit, along the motion; ``piece`` (H, T) uint32.
    """

    s: np.ndarray
    row: np.ndarray
    param: np.ndarray
    positions: np.ndarray
    tangents: np.ndarray

    @property
    def piece(self) -> np.ndarray:
        """Return the piece index (H, T) uint32 of every handle."""
        return piece_of_row(self.row)


def _verified(route, placed, d, converged, cols):
    """Return which links (H - 1, T) of (s, row, p, x, y, dx, dy) are certified (docs)."""
    s, row, p, px, py, dpx, dpy = placed
    d_col = d[:, None]
    ux = px[:-1] - px[1:]
    uy = py[:-1] - py[1:]
    f = ux * ux
    f += uy * uy
    f -= d_col * d_col
    ok = np.abs(f) <= (2e-11 * d_col) * (1.0 + d_col)
    back = ux * dpx[1:]
    back += uy * dpy[1:]
    rows = route.rows(row)              # one int when every handle is on one row
    rear = rows if isinstance(rows, int) else row[1:]
    ok &= route.sign[rear] * back > 0.0
    ok &= s[1:] <= s[:-1] - d_col * (1.0 - 1e-12)
    ok &= converged[None, :]
    with np.errstate(invalid='ignore'):
        tv = route.turning_at(rows, p)
    if isinstance(rows, int):
        limit = _ARC_LIMIT if route._kind[rows] == ARC else TURN_LIMIT
    else:
        limit = np.where((row[1:] == row[:-1]) & (route._kind[rear] == ARC), _ARC_LIMIT,
                         TURN_LIMIT)
    turned = tv[:-1] - tv[1:] > limit + 1e-15 * np.abs(tv[:-1])
    unsure = ok & turned
    if unsure.any():
        # turned too far, but maybe S-shaped: what the certificate needs is the spread
        k, j = np.nonzero(unsure)
        spread = route.turns.spread(row[k + 1, j], p[k + 1, j], row[k, j], p[k, j])
        turned[k, j] = ~(spread <= np.broadcast_to(limit, turned.shape)[k, j])
        walk = turned[k, j]
        if walk.any():
            k, j = k[walk], j[walk]
            front = np.stack((px[k, j], py[k, j]), axis=-1)
            found = walk_back(route, s[k, j], front, d[k], k, cols[j])
            turned[k, j] = ~(np.abs(found - s[k + 1, j]) <= 1e-9 * (1.0 + np.abs(found)))
    return ok & ~turned


def _refresh(route, placed, cols):
    """Recompute rows, parameters, points and dX/dp of the columns ``cols`` from their s."""
    s, row, p, px, py, dpx, dpy = placed
    row[:, cols], p[:, cols] = route.native(s[:, cols])
    points, deriv = route.points_at(row[:, cols], p[:, cols])
    px[:, cols], py[:, cols] = points[..., 0], points[..., 1]
    dpx[:, cols], dpy[:, cols] = deriv[..., 0], deriv[..., 1]


def _repair(route, placed, d, ok, cols):
    """
    Re-place, in ``placed``, the columns whose links failed (in place).

    Each bad column keeps its verified links before the first failing one k0 and gets the
    chain from there on link by link from the certified walk.  (Solving the chain behind k0
    again by Newton was no faster on the contest's frames and up to 10x slower on paths
    whose corners fail link after link, such as a zigzag.)
    """
    s = placed[0]
    px, py = placed[3], placed[4]
    bad = ~ok.all(axis=0)
    first = np.argmin(ok, axis=0)
    for k0 in np.unique(first[bad]):
        checkpoint()
        which = np.flatnonzero(bad & (first == k0))
        s[k0:, which] = _sequential(route, s[k0, which], d[k0:], k0, cols[which],
                                    front=np.stack((px[k0, which], py[k0, which]), axis=-1))
        _refresh(route, placed, which)


def _place(route, s0, d, cols):
    """Return (s, row, p, x, y, dx, dy), each (H, T), of the handles placed behind s0 (T,)."""
    row, p, px, py, dpx, dpy, converged = chain_newton(route, s0, d)
    with np.errstate(invalid='ignore'):
        s = route.s_of(row, p)
    s[0] = s0
    placed = (s, row, p, px, py, dpx, dpy)
    ok = _verified(route, placed, d, converged, cols)
    if not ok.all():
        _repair(route, placed, d, ok, cols)
    return placed


def _sequential(route, s0, d, k_offset, cols, front=None):
    """
    Place the handles behind s0 (T,) link by link with the certified walk: s (H, T).

    ``k_offset`` is the index of the handle at s0 (named in a ChainError), ``front`` its
    points (T, 2) if known.
    """
    out = np.empty((d.size + 1, s0.size))
    out[0] = s0
    for k in range(d.size):
        checkpoint()
        if k or front is None:
            front = route.evaluate(out[k])[1]
        out[k + 1] = walk_back(route, out[k], front, d[k], k_offset + k, cols)
    return out


def place_chain(route, s_head, link_lengths) -> ChainPlacement:
    """
    Place every handle behind the head on ``route``: each the first point met walking back.

    Exact to round-off, every link certified (docs/kinematics.md#chain).

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The path, arc length s (m); straight (or the contest's spiral) before its start.
    s_head : float or array_like, shape (T,)
        Arc length (m) of the head's front handle (handle 0) in each of T frames, <= s_max.
    link_lengths : array_like, shape (H - 1,)
        Distance (m) from handle k to handle k + 1 (``BenchGeometry.link_lengths()``).

    Returns
    -------
    ChainPlacement
        The H handles in T columns (one column for a scalar ``s_head``).

    Raises
    ------
    ValueError
        Link lengths not finite and positive, ``s_head`` not finite or not 0-D / 1-D.
    ChainError
        The head beyond the end of the route, or a handle that finds no point behind within
        the walk's step budget (naming the time index and the handle).

    Examples
    --------
    A corner at (3, 0), the head 1 m up the second leg, a 2 m link: the rear handle is where the
    circle of radius 2 about (3, 1) meets the first leg, x = 3 - sqrt(3).

    >>> from dragon_kinematics.route import Route
    >>> corner = Route.from_points([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])
    >>> placed = place_chain(corner, [4.0], [2.0])
    >>> placed.positions[:, 0].round(12).tolist(), round(3.0 - 3.0 ** 0.5, 12)
    ([[3.0, 1.0], [1.267949192431, 0.0]], 1.267949192431)

    """
    d = check_links(link_lengths)
    s0 = _check_head(route, s_head)
    if s0.size == 0:
        empty = np.empty((d.size + 1, 0))
        return ChainPlacement(empty, np.zeros(empty.shape, dtype=np.intp), empty.copy(),
                              np.empty(empty.shape + (2,)), np.empty(empty.shape + (2,)))
    parts = []
    for i in range(0, s0.size, _MAX_COLUMNS):
        checkpoint()
        cols = np.arange(i, min(i + _MAX_COLUMNS, s0.size))
        parts.append(_place(route, s0[cols], d, cols))
    if len(parts) == 1:
        s, row, p, px, py, dpx, dpy = parts[0]
    else:
        s, row, p, px, py, dpx, dpy = (np.concatenate(a, axis=1) for a in zip(*parts))
    inv = route.sign[route.rows(row)] / np.sqrt(dpx * dpx + dpy * dpy)
    tangents = np.stack((dpx * inv, dpy * inv), axis=-1)
    return ChainPlacement(s=s, row=row, param=p, positions=np.stack((px, py), axis=-1),
                          tangents=tangents)


def speeds_and_links(positions, tangents, head_speed):
    """
    Return (signed speeds (H, ...) m/s, link vectors u = P_k - P_{k+1} (H-1, ..., 2) m).

    positions, tangents (H, ..., 2); head_speed (m/s) scalar or of shape ``...``. ValueError for a
    non-finite head speed, ChainError where a link does not point forward at its rear handle.
    """
    v0 = np.asarray(head_speed, dtype=float)
    if not np.isfinite(v0).all():
        raise ValueError('head_speed must be finite')
    u = positions[:-1] - positions[1:]
    ux, uy = u[..., 0], u[..., 1]
    front = tangents[:-1, ..., 0] * ux
    front += tangents[:-1, ..., 1] * uy
    back = tangents[1:, ..., 0] * ux
    back += tangents[1:, ..., 1] * uy
    if not (back > 0.0).all():
        raise ChainError('a link does not point forward along the path at its rear handle '
                         '(u . T <= 0): speed undefined')
    v = np.empty(positions.shape[:-1])
    v[0] = 1.0
    np.divide(front, back, out=front)
    np.cumprod(front, axis=0, out=v[1:])
    v *= v0
    return v, u
