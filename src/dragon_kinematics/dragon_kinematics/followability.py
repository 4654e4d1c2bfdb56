"""
Can the chain follow a route? Scanning a whole motion for handles that leap along the path.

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

import numpy as np

from .arguments import ChainError
from .arguments import positive
from .chain import check_links
from .chain import place_chain
from .chain import TURN_LIMIT
from .interrupt import checkpoint

__all__ = ['check_followable']

#: Placements one failing grid step of the certificate scan may spend halving (a true failure
#: needs ~60: 30 levels, left half first)
_BISECTION_BUDGET = 400
#: Suspected leaps narrowed together (9 frames each, so ~2,300 frames a round at most).
_CANDIDATES_AT_ONCE = 256
#: Grid steps whose suspects are narrowed together: the earliest leap ends the search, so a
#: hairpin's later handles are never bisected (2.0 s to 0.3 s on a 45 m hairpin here).
_STEPS_AT_ONCE = 32


def link_ratios(placement, heads=None, head_speed=None):
    """
    Return each link's speed ratio (H - 1, T): handle k + 1's speed over handle k's.

    Parameters
    ----------
    placement : dragon_kinematics.chain.ChainPlacement
        H handles in T frames.
    heads, head_speed : array_like (T,) and float, optional
        The frames' head positions (m) and the head speed (m/s), to name a failure's time.

    Returns
    -------
    ndarray, shape (H - 1, T)
        (T_k . u) / (T_k+1 . u), u = P_k - P_k+1 (d/dt |u|^2 = 0), signed.

    Raises
    ------
    ChainError
        Where a link does not point forward at its rear handle (T_k+1 . u <= 0: the speed is
        undefined there), naming the earliest frame and its first such handle.

    Examples
    --------
    On a circle every chord makes equal angles with the tangents at its ends:

    >>> import math
    >>> from dragon_kinematics.chain import place_chain
    >>> from dragon_kinematics.route import ArcSpec, Route
    >>> arc = Route.from_pieces([ArcSpec((0.0, 0.0), 4.0, 0.0, math.pi)])
    >>> link_ratios(place_chain(arc, [10.0], [2.0, 3.0])).round(12).tolist()
    [[1.0], [1.0]]

    """
    u = placement.positions[:-1] - placement.positions[1:]
    back = np.einsum('...i,...i->...', u, placement.tangents[1:])
    if not (back > 0.0).all():
        k, j = min(np.argwhere(~(back > 0.0)).tolist(), key=lambda kj: (kj[1], kj[0]))
        when = (f't = {heads[j] / head_speed:.6g} s' if heads is not None
                else f'time index {j}')
        raise ChainError(f'at {when} handle {k + 1}: the link to handle {k} does not point '
                         'forward along the path (a turn the chain cannot follow)')
    return np.einsum('...i,...i->...', u, placement.tangents[:-1]) / back


def _leap_links(s, ratios, tolerance_s=1e-9):
    """
    Return which handles (H - 1, T - 1) moved too far between neighbouring frames of ``s``.

    Handle k + 1 (row k) is suspect on step j when it moved more than twice what its link's
    ratio allows for its front handle's own move: a handle that leaps is flagged by its own
    link, and a fast front handle does not flag every handle behind it.
    """
    moved = np.abs(np.diff(s, axis=-1))
    allowed = 2.0 * np.maximum(np.abs(ratios[..., :-1]), np.abs(ratios[..., 1:])) * moved[:-1]
    allowed += tolerance_s * (1.0 + np.abs(s[1:, ..., 1:]))
    return moved[1:] > allowed


def _bisect_leaps(route, links, lo, hi, k, head_speed):
    """
    Narrow suspected leaps of handles ``k`` (C,) on head intervals [lo, hi] (m), all at once.

    Each round splits every interval in 8 and keeps its first part on which handle k still
    moves more than twice what its link allows (``_leap_links``): a leap survives to a width
    of 1e-9 m of head travel, a fast but continuous motion does not. Returns (where m, size
    m), each (C,), NaN where the motion is continuous after all.
    """
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    where, size = np.full(lo.size, np.nan), np.full(lo.size, np.nan)
    live = np.arange(lo.size)
    d = links[:int(k.max())]
    fractions = np.linspace(0.0, 1.0, 9)
    while live.size:
        checkpoint()
        heads = lo[live, None] + (hi[live] - lo[live])[:, None] * fractions
        cols = np.arange(heads.size).reshape(heads.shape)
        kk = k[live][:, None]
        placement = place_chain(route, heads.ravel(), d)
        ratios = link_ratios(placement, heads.ravel(), head_speed)
        pair = np.stack((placement.s[kk - 1, cols], placement.s[kk, cols]))     # (2, L, 9)
        jumps = _leap_links(pair, ratios[kk - 1, cols][None])[0]
        leaping = jumps.any(axis=1)
        i = np.argmax(jumps, axis=1)
        rows = np.arange(live.size)
        lo[live], hi[live] = heads[rows, i], heads[rows, i + 1]
        narrow = leaping & (hi[live] - lo[live] <= 1e-9 * (1.0 + np.abs(hi[live])))
        where[live[narrow]] = lo[live[narrow]]
        size[live[narrow]] = np.abs(pair[1, rows, i + 1] - pair[1, rows, i])[narrow]
        live = live[leaping & ~narrow]
    return where, size


@dataclass(frozen=True)
class Followability:
    """
    What ``check_followable`` found on a route the chain can follow.

    monotone: every link's stretch of path turned by at most a right angle throughout, which
    proves that every handle moves forward and continuously all along (no leap anywhere, not
    only at the samples) and is what the contact search's travel bound needs
    (``dragon_collision.route_contact.first_contact_on_route``). Otherwise time (s), handle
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
        """Raise ChainError saying where the contact search's certificate does not hold."""
        if not self.monotone:
            raise ChainError(
                f'at t = {self.time:.6g} s handle {self.handle}: the path between it and '
                f'handle {self.handle - 1} turns by {self.turning:.3g} rad, more than a right '
                'angle, so handles may move backwards and the first contact cannot be '
                'certified')


def _beyond_limit(tv_front, tv_rear):
    """Whether tv_front - tv_rear > TURN_LIMIT, allowing the round-off of long prefix sums."""
    return tv_front - tv_rear > TURN_LIMIT + 1e-15 * np.abs(tv_front)


def _swept_beyond(route, placement):
    """Return (beyond (H - 1, T - 1) bool, tv (H, T)): link j's swept turning over step i."""
    tv = route.turning_at(placement.row, placement.param)
    return _beyond_limit(tv[:-1, 1:], tv[1:, :-1]), tv


def _uncertified_in(route, d, lo, hi, budget):
    """
    Return (head s, link j, turning) of the earliest uncertified moment in [lo, hi], or None.

    A step is certified when every link's swept turning is at most ``TURN_LIMIT`` (module
    docstring); a failing step is halved, left half first, down to 1e-9 m of head travel,
    where the turning of the link's own stretch is reported. ``budget``: a one-element list
    of placements left (a search that runs out gives up: uncertified at lo).
    """
    beyond, tv = _swept_beyond(route, place_chain(route, [lo, hi], d))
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
        beyond, _ = _swept_beyond(route, place_chain(route, heads, d))
        for k in np.flatnonzero(beyond.any(axis=0)):
            found = _uncertified_in(route, d, heads[k], heads[k + 1], [_BISECTION_BUDGET])
            if found is not None:
                return found
    return None


def _first_leap(route, d, step, head_speed):
    """Return (head s, handle k, leap size m) of the earliest leap seen on the grid, or None."""
    n = max(int(np.ceil(route.length / step)), 1)
    grid = np.linspace(0.0, route.length, n + 1)
    for i in range(0, n, 256):
        checkpoint()
        heads = grid[i:min(i + 256, n) + 1]
        placement = place_chain(route, heads, d)
        suspect = _leap_links(placement.s, link_ratios(placement, heads, head_speed))
        k, j = np.nonzero(suspect)
        order = np.lexsort((k, j))      # by step, then handle
        j, k = j[order], k[order] + 1
        first = 0
        while first < j.size:
            # Whole steps only, the earliest first: a leap found in them is before any later
            # step's candidate, so the search ends there.
            last = min(j[min(first + _CANDIDATES_AT_ONCE, j.size) - 1],
                       j[first] + _STEPS_AT_ONCE - 1)
            end = int(np.searchsorted(j, last, side='right'))
            where, size = _bisect_leaps(route, d, heads[j[first:end]], heads[j[first:end] + 1],
                                        k[first:end], head_speed)
            if not np.isnan(where).all():
                c = np.nanargmin(where)   # the earliest; of those the first (smallest handle)
                return where[c], int(k[first + c]), size[c]
            first = end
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
    ChainError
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
    ... except ChainError as error:
    ...     print(error)  # doctest: +ELLIPSIS
    at t = 12 s handle 1: its point at the spacing leaps 3.76 m along the path (...)
    >>> check_followable(Route.from_points([(0, 0), (10, 0), (10, 5)]), [2.0], 1.0).monotone
    True

    """
    d = check_links(links)
    head_speed = positive('head_speed', head_speed)
    step = float(d.min()) / 4.0 if step is None else positive('step', step)
    where = _first_uncertified(route, d, step)
    if where is None:
        return Followability(True)
    leap = _first_leap(route, d, step / 4.0, head_speed)
    if leap is not None:
        s_head, k, size = leap
        raise ChainError(f'at t = {s_head / head_speed:.6g} s handle {k}: its point at the '
                         f'spacing leaps {size:.3g} m along the path (a turn the chain cannot '
                         'follow)')
    s_head, j, turning = where
    return Followability(False, float(s_head) / head_speed, j + 1, float(turning))
