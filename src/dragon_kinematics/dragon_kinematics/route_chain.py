"""
The chain on a route: every handle the first point met walking back from the one in front.

Handle 0 (the head's front handle) is at s_head on a ``route.Route``; handle k + 1 is the first
point of the path behind handle k whose distance to it is the link length d_k (before s = 0 the
path is the straight extension, so such a point always exists). ``place_on_route`` answers
every handle of T frames; ``check_followable`` scans a whole motion for the places where a
handle's point leaps along the path (a turn the chain cannot follow).

The walk back, and why its cost does not grow with the vertices. A global Newton places all
handles of all frames at once (the chord equations |P(s_k) - P(s_k+1)|^2 = d_k^2 have a lower
bidiagonal Jacobian: one cumulative product and sum per step), locating each s by a binary
search over the pieces (log N). Its answer is then certified link by link without looking at
the pieces in between: if the tangent turns in all by less than pi / 2 over a link's stretch
[s_k+1, s_k] (the route's total absolute turning, corners included, ``Route.turning``: a
prefix sum, O(1) per link), any two tangents there make an acute angle, so the chord grows
strictly along the stretch: the root is simple and the first one. Links that fail (sharp
corners, a chord at a non-converged Newton) are placed by the certified walk of
``_route_walk`` and the chain behind them solved again. So a frame costs a few Newton steps of
O(H log N), whatever the number of vertices on a smooth route; only the links across a corner
sharper than the certificate's pi / 2 pay for the walk, piece by piece.

Following the route. The first point behind moves continuously with the head while it is a
simple root and no nearer point reaches the spacing; past a corner turning more than a right
angle a nearer point appears and the handle leaps. ``check_followable`` proves the motion
continuous and forward between samples t0 < t1 when, for every link j, the stretch
R_j = [s_j+1(t0), s_j(t1)] turns by at most a right angle (tv(s_j(t1)) - tv(s_j+1(t0)) <= pi / 2):
by induction from the head (which moves forward), if handle j moves forward on [t0, t1] its
point stays in R_j, where any two tangents make an angle of at most pi / 2, so walking back
from it the chord grows strictly all over R_j, reaching d within it (the far end of R_j is at
least d away, and moves away as handle j advances): one simple root, continuous in time (no
leap), and the link points forward at both ends (T_j . u >= 0, T_j+1 . u > 0), so handle j + 1
moves forward too. Where that fails at the finest bisection (a link spanning more than a right
angle of turning) the sampled test takes over: between neighbouring samples a leaping handle
moves further than its speed allows, and bisection tells a leap from a fast motion.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ._route_walk import RouteError, walk_back
from .arguments import positive
from .interrupt import checkpoint
from .velocities import speeds_and_links

__all__ = ['check_followable', 'Followability', 'handle_ratios', 'place_on_route',
           'RouteError', 'RoutePlacement', 'TURN_LIMIT']

_MAX_COLUMNS = 1024          # frames solved together by one Newton
_MAX_DEPTH = 8               # nested re-solves behind failing links, then link by link
#: Placements one failing grid step of the certificate scan may spend halving (a true failure
#: needs ~60: 30 levels, left half first)
_BISECTION_BUDGET = 400
#: Largest turning (rad) of a link's stretch of path the certificates accept: a right angle
#: (with the round-off of a right-angle corner).
TURN_LIMIT = 0.5 * np.pi + 1e-12


class RoutePlacement(NamedTuple):
    """
    Handles placed on a route at T head positions, H handles.

    positions (H, T, 2) m; s (H, T) arc length along the route (m, < 0 on the extension);
    piece (H, T) uint32: the index of the piece each handle is on (0 on the extension; a
    joint belongs to the later piece). The tangents are ``route.tangent(s)``.

    Two handles 1 m apart on a 3 m line with the head 0.5 m along: the second is on the
    extension, half a metre behind the start (and unpacks as a tuple):

    >>> from dragon_kinematics.route import Route
    >>> positions, s, piece = place_on_route(Route.from_points([(0, 0), (3, 0)]), 0.5, [1.0])
    >>> s[:, 0].tolist(), piece[:, 0].tolist()
    ([0.5, -0.5], [0, 0])
    """

    positions: np.ndarray
    s: np.ndarray
    piece: np.ndarray


def _check_links(links):
    d = np.asarray(links, dtype=float)
    if d.ndim != 1 or d.size < 1:
        raise ValueError('links must be a non-empty 1-D array')
    if not np.isfinite(d).all() or (d <= 0.0).any():
        raise ValueError('links must be finite and positive')
    return d


def _check_head(route, s_head):
    s_head = np.asarray(s_head, dtype=float)
    if s_head.ndim > 1:
        raise ValueError('s_head must be a scalar or a 1-D array (T,)')
    if not np.isfinite(s_head).all():
        raise ValueError('s_head must be finite')
    if s_head.size and float(s_head.max()) > route.length:
        raise ValueError(f'head s = {float(s_head.max())!r} m is beyond the end of the path '
                         f'(length {route.length!r} m)')
    return np.atleast_1d(s_head)


def _newton(route, s0, d, max_iter=40):
    """
    Return (s (H, T), converged (T,)): the global Newton on the chord equations from sigma = d.

    A column converges when its largest step falls below 1e-12 m; steps are limited to a
    quarter of a link (a link nearly perpendicular to the path at its rear handle).
    """
    s = s0[None, :] - np.concatenate(([0.0], np.cumsum(d)))[:, None]
    d_col = d[:, None]
    converged = np.zeros(s0.size, dtype=bool)
    live = np.arange(s0.size)
    for _ in range(max_iter):
        sl = s[:, live]
        _, p, t = route.evaluate(sl)
        u = p[:-1] - p[1:]
        f = np.einsum('...i,...i->...', u, u) - d_col * d_col
        front = np.einsum('...i,...i->...', u, t[:-1])
        back = np.einsum('...i,...i->...', u, t[1:])
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            prod = np.cumprod(front / back, axis=0)
            delta = np.cumsum(f / (2.0 * back) / prod, axis=0) * prod
        finite = np.isfinite(delta).all(axis=0)
        delta[:, ~finite] = 0.0
        np.clip(delta, -0.25 * d_col, 0.25 * d_col, out=delta)
        sl[1:] += delta
        np.minimum(sl, route.length, out=sl)
        s[:, live] = sl
        step = np.abs(delta).max(axis=0)
        done = (step < 1e-12) & finite
        converged[live[done]] = True
        live = live[~done & finite]
        if not live.size:
            break
    return s, converged


def _verified(route, s, d, converged):
    """
    Return which links (H - 1, T) are certified (module docstring): chord, order, turning.

    The chord within 1e-11 (1 + d) m, the rear handle at least d behind, the chord growing at
    the rear handle, and the stretch turning by less than pi / 2 in all.
    """
    _, p, t = route.evaluate(s)
    u = p[:-1] - p[1:]
    d_col = d[:, None]
    chord2 = np.einsum('...i,...i->...', u, u)
    ok = np.abs(chord2 - d_col * d_col) <= 2e-11 * d_col * (1.0 + d_col)
    ok &= np.einsum('...i,...i->...', u, t[1:]) > 0.0
    ok &= s[1:] <= s[:-1] - d_col * (1.0 - 1e-12)
    tv = route.turning(s)
    ok &= ~_beyond_limit(tv[:-1], tv[1:])
    ok &= converged[None, :]
    return ok


def _place(route, s0, d, k_offset, cols, depth=0):
    """Return s (H, T) of the handles k_offset ... placed behind s0 (T,); cols: time indices."""
    s, converged = _newton(route, s0, d)
    s[0] = s0
    ok = _verified(route, s, d, converged)
    bad = ~ok.all(axis=0)
    if bad.any():
        first = np.argmin(ok, axis=0)
        for k0 in np.unique(first[bad]):
            checkpoint()
            which = np.flatnonzero(bad & (first == k0))
            front = route.evaluate(s[k0, which])[1]
            s[k0 + 1, which] = walk_back(route, s[k0, which], front, d[k0], k_offset + k0,
                                         cols[which])
            if k0 + 1 < d.size:
                if depth < _MAX_DEPTH:
                    s[k0 + 1:, which] = _place(route, s[k0 + 1, which], d[k0 + 1:],
                                               k_offset + k0 + 1, cols[which], depth + 1)
                else:
                    s[k0 + 1:, which] = _sequential(route, s[k0 + 1, which], d[k0 + 1:],
                                                    k_offset + k0 + 1, cols[which])
    return s


def _sequential(route, s0, d, k_offset, cols):
    """Place the handles behind s0 (T,) link by link with the certified walk: s (H, T)."""
    out = np.empty((d.size + 1, s0.size))
    out[0] = s0
    for k in range(d.size):
        front = route.evaluate(out[k])[1]
        out[k + 1] = walk_back(route, out[k], front, d[k], k_offset + k, cols)
    return out


def place_on_route(route, s_head, links) -> RoutePlacement:
    """
    Place every handle behind the head on ``route``: each the first point met walking back.

    Global Newton, each link certified by the route's turning over its stretch, the others
    placed by the certified walk (module docstring): exact to round-off.

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The path, arc length s (m) from its first point; straight before it.
    s_head : float or array_like, shape (T,)
        Arc length (m) of the head's front handle (handle 0) in each of T frames, at most
        ``route.length`` (any s < 0 is on the extension).
    links : array_like, shape (H - 1,)
        Distance (m) from handle k to handle k + 1 (``BenchGeometry.link_lengths()``).

    Returns
    -------
    RoutePlacement
        positions (H, T, 2), s (H, T), piece (H, T) uint32.

    Raises
    ------
    ValueError
        Links not finite and positive, s_head not finite, not 0-D / 1-D or beyond the end.
    RouteError
        A handle finds no point behind within the walk's step budget (naming the time index
        and the handle).

    Examples
    --------
    A right-angle corner at (3, 0): with the head 1 m up the second leg and a 2 m link, the
    rear handle is where the circle of radius 2 about (3, 1) meets the first leg, at
    x = 3 - sqrt(3):

    >>> from dragon_kinematics.route import Route
    >>> corner = Route.from_points([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])
    >>> placed = place_on_route(corner, [4.0], [2.0])
    >>> placed.positions[:, 0].round(12).tolist(), placed.piece[:, 0].tolist()
    ([[3.0, 1.0], [1.267949192431, 0.0]], [1, 0])
    >>> round(3.0 - 3.0 ** 0.5, 12)
    1.267949192431

    """
    d = _check_links(links)
    s0 = _check_head(route, s_head)
    if s0.size == 0:
        empty = np.empty((d.size + 1, 0))
        return RoutePlacement(np.empty(empty.shape + (2,)), empty,
                              np.zeros(empty.shape, dtype=np.uint32))
    parts = []
    for i in range(0, s0.size, _MAX_COLUMNS):
        checkpoint()
        cols = np.arange(i, min(i + _MAX_COLUMNS, s0.size))
        parts.append(_place(route, s0[cols], d, 0, cols))
    s = parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)
    row, positions, _ = route.evaluate(s)
    piece = np.maximum(row.astype(np.int64) - 1, 0).astype(np.uint32)
    return RoutePlacement(positions, s, piece)


def handle_ratios(route, placement, tangents=None):
    """
    Return the signed handle speeds at unit head speed (H, T) of a ``RoutePlacement``.

    ``tangents``: ``route.tangent(placement.s)`` if known. Raises RouteError naming the frame
    and handle where a link does not point forward at its rear handle (a degenerate root: the
    speed is undefined there).
    """
    if tangents is None:
        tangents = route.tangent(placement.s)
    u = placement.positions[:-1] - placement.positions[1:]
    back = np.einsum('...i,...i->...', u, tangents[1:])
    if not (back > 0.0).all():
        k, j = np.argwhere(~(back > 0.0))[0]
        raise RouteError(f'at time index {j} handle {k + 1}: the link to handle {k} does not '
                         'point forward along the path (a turn the chain cannot follow)')
    return speeds_and_links(placement.positions, tangents, 1.0)[0]


def _leap_candidates(s, ratios, h):
    """Return (step j, handle k) pairs (sorted by j, then k) where a handle moved too far."""
    jump = np.abs(np.diff(s, axis=1))
    allowed = 2.0 * np.maximum(np.abs(ratios[:, :-1]), np.abs(ratios[:, 1:])) * h
    allowed += 1e-9 * (1.0 + np.abs(s[:, 1:]))
    k, j = np.nonzero(jump > allowed)
    order = np.lexsort((k, j))
    return j[order], k[order]


def _bisect_leap(route, links, lo, hi, k):
    """
    Narrow a suspected leap of handle k on head positions [lo, hi] (m); (where, size) or None.

    Splits the interval in 8 and keeps the first part on which handle k still moves more than
    twice its speed allows; a leap survives to a width of 1e-9 m of head travel, a fast but
    continuous motion does not.
    """
    d = links[:k]
    while True:
        checkpoint()
        heads = np.linspace(lo, hi, 9)
        placement = place_on_route(route, heads, d)
        s, ratios = placement.s[k], np.abs(handle_ratios(route, placement)[k])
        width = heads[1] - heads[0]
        jumps = np.abs(np.diff(s)) > (2.0 * np.maximum(ratios[:-1], ratios[1:]) * width
                                      + 1e-9 * (1.0 + np.abs(s[1:])))
        if not jumps.any():
            return None
        i = int(np.argmax(jumps))
        lo, hi = heads[i], heads[i + 1]
        if hi - lo <= 1e-9 * (1.0 + abs(hi)):
            return lo, abs(s[i + 1] - s[i])


@dataclass(frozen=True)
class Followability:
    """
    What ``check_followable`` found on a route the chain can follow.

    monotone: every link's stretch of path turned by at most a right angle throughout, which
    proves that every handle moves forward and continuously all along (no leap anywhere, not
    only at the samples) and is what the contact search's travel bound needs
    (``dragon_collision.contact_search.first_contact_on_route``). Otherwise time (s), handle
    (the rear handle of that link) and turning (rad) say where it first did not.

    >>> from dragon_kinematics.route import Route
    >>> check_followable(Route.from_points([(0, 0), (10, 0), (10, 5)]), [2.0], 1.0)
    Followability(monotone=True, time=None, handle=None, turning=None)
    """

    monotone: bool
    time: float = None
    handle: int = None
    turning: float = None

    def require_monotone(self):
        """Raise RouteError saying where the contact search's certificate does not hold."""
        if not self.monotone:
            raise RouteError(
                f'at t = {self.time:.6g} s handle {self.handle}: the path between it and '
                f'handle {self.handle - 1} turns by {self.turning:.3g} rad, more than a right '
                'angle, so handles may move backwards and the first contact cannot be '
                'certified')


def _beyond_limit(tv_front, tv_rear):
    """Whether tv_front - tv_rear > TURN_LIMIT, allowing the round-off of long prefix sums."""
    return tv_front - tv_rear > TURN_LIMIT + 1e-15 * np.abs(tv_front)


def _swept_beyond(route, s):
    """Return (beyond (H - 1, T - 1) bool, tv (H, T)): link j's swept turning over step i."""
    tv = route.turning(s)
    return _beyond_limit(tv[:-1, 1:], tv[1:, :-1]), tv


def _uncertified_in(route, d, lo, hi, budget):
    """
    Return (head s, link j, turning) of the earliest uncertified moment in [lo, hi], or None.

    A step is certified when every link's swept turning is at most ``TURN_LIMIT`` (module
    docstring); a failing step is halved, left half first, down to 1e-9 m of head travel,
    where the turning of the link's own stretch is reported. ``budget``: a one-element list
    of placements left (a search that runs out gives up: uncertified at lo).
    """
    beyond, tv = _swept_beyond(route, place_on_route(route, [lo, hi], d).s)
    bad = np.flatnonzero(beyond[:, 0])
    if not bad.size:
        return None
    budget[0] -= 2
    if hi - lo <= 1e-9 * (1.0 + abs(hi)) or budget[0] <= 0:
        j = int(bad[0])
        return lo, j, float(tv[j, 1] - tv[j + 1, 1])
    checkpoint()
    mid = 0.5 * (lo + hi)
    return (_uncertified_in(route, d, lo, mid, budget)
            or _uncertified_in(route, d, mid, hi, budget))


def _first_uncertified(route, d, step):
    """Return (head s, link j, turning) of the first uncertified moment of the motion, or None."""
    n = max(int(np.ceil(route.length / step)), 1)
    grid = np.linspace(0.0, route.length, n + 1)
    for i in range(0, n, 256):
        checkpoint()
        heads = grid[i:min(i + 256, n) + 1]
        beyond, _ = _swept_beyond(route, place_on_route(route, heads, d).s)
        for k in np.flatnonzero(beyond.any(axis=0)):
            found = _uncertified_in(route, d, heads[k], heads[k + 1], [_BISECTION_BUDGET])
            if found is not None:
                return found
    return None


def _first_leap(route, d, step, head_speed):
    """Return (head s, handle k, leap size m) of the earliest leap seen on the grid, or None."""
    n = max(int(np.ceil(route.length / step)), 1)
    grid = np.linspace(0.0, route.length, n + 1)
    h = route.length / n
    found = None
    for i in range(0, n, 256):
        checkpoint()
        heads = grid[i:min(i + 256, n) + 1]
        placement = place_on_route(route, heads, d)
        try:
            ratios = handle_ratios(route, placement)
        except RouteError as error:
            raise RouteError(_at_time(str(error), heads, head_speed)) from None
        for j, k in zip(*_leap_candidates(placement.s, ratios, h)):
            if found is not None and heads[j] >= found[0]:
                break
            hi = heads[j + 1] if found is None else min(heads[j + 1], found[0])
            leap = _bisect_leap(route, d, heads[j], hi, k)
            if leap is not None and (found is None or leap[0] < found[0]):
                found = (leap[0], k, leap[1])
        if found is not None:
            return found
    return None


def check_followable(route, links, head_speed, step=None) -> Followability:
    """
    Scan the whole motion (head from s = 0 to the end) for a turn the chain cannot follow.

    First the certificate: on a grid of head positions (``step``, default the shortest link
    / 4) every link's path stretch, swept over each grid step, must turn by at most a right
    angle; failing steps are halved. Where it holds throughout, every handle moves forward
    and continuously: no leap can hide between samples (module docstring). Where it does
    not, every handle is also placed on a grid of a quarter of that step and, between
    neighbouring samples, must not move more than twice its exact speed allows; otherwise
    the interval is bisected to 1e-9 m of head travel to tell a leap of its point along the
    path from a fast but continuous motion. Leaps shorter than about step x its speed ratio
    can pass unseen there (a corner within a degree or so of a right angle, where the leap
    vanishes).

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The path.
    links : array_like, shape (H - 1,)
        Link lengths (m).
    head_speed : float
        Head speed (m/s), only to report the time.
    step : float, optional
        Grid spacing (m of head travel).

    Returns
    -------
    Followability
        ``monotone`` True when the certificate holds throughout, else where it first failed.

    Raises
    ------
    RouteError
        'at t = X s handle k: ...' at the earliest leap (the smallest handle then).
    ValueError
        Bad links, head speed or step.

    Examples
    --------
    A hairpin: 10 m along +x, then back at 20 degrees to the first leg. Once the head is a
    link (2 m) past the corner, the second handle's first point at the spacing jumps from the
    first leg to the corner, 2 x 2 m x cos 20 deg = 3.76 m forward (at t = 12 s at 1 m/s):

    >>> from dragon_kinematics.route import Route
    >>> import math
    >>> a = math.radians(160.0)
    >>> hairpin = Route.from_points([(0, 0), (10, 0), (10 + 5 * math.cos(a), 5 * math.sin(a))])
    >>> try:
    ...     check_followable(hairpin, [2.0], 1.0)
    ... except RouteError as error:
    ...     print(error)  # doctest: +ELLIPSIS
    at t = 12 s handle 1: its point at the spacing leaps 3.76 m along the path (...)
    >>> check_followable(Route.from_points([(0, 0), (10, 0), (10, 5)]), [2.0], 1.0).monotone
    True

    """
    d = _check_links(links)
    head_speed = positive('head_speed', head_speed)
    step = float(d.min()) / 4.0 if step is None else positive('step', step)
    where = _first_uncertified(route, d, step)
    if where is None:
        return Followability(True)
    leap = _first_leap(route, d, step / 4.0, head_speed)
    if leap is not None:
        s_head, k, size = leap
        raise RouteError(f'at t = {s_head / head_speed:.6g} s handle {k}: its point at the '
                         f'spacing leaps {size:.3g} m along the path (a turn the chain cannot '
                         'follow)')
    s_head, j, turning = where
    return Followability(False, float(s_head) / head_speed, j + 1, float(turning))


def _at_time(message, heads, head_speed):
    """Rewrite 'at time index j' of a frame error as 'at t = X s'."""
    if message.startswith('at time index '):
        j, rest = message[len('at time index '):].split(' ', 1)
        return f'at t = {heads[int(j)] / head_speed:.6g} s {rest}'
    return message
