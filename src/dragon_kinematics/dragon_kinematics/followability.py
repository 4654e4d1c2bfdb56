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
from .chain import speeds_and_links
from .chain import TURN_LIMIT
from .interrupt import checkpoint

__all__ = ['check_followable', 'Followability', 'handle_ratios']

#: Placements one failing grid step of the certificate scan may spend halving (a true failure
#: needs ~60: 30 levels, left half first)
_BISECTION_BUDGET = 400


def handle_ratios(placement):
    """
    Return the signed handle speeds at unit head speed (H, T) of a ``ChainPlacement``.

    Raises ChainError naming the frame
    and handle where a link does not point forward at its rear handle (a degenerate root: the
    speed is undefined there).
    """
    tangents = placement.tangents
    u = placement.positions[:-1] - placement.positions[1:]
    back = np.einsum('...i,...i->...', u, tangents[1:])
    if not (back > 0.0).all():
        k, j = np.argwhere(~(back > 0.0))[0]
        raise ChainError(f'at time index {j} handle {k + 1}: the link to handle {k} does not '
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
        placement = place_chain(route, heads, d)
        s, ratios = placement.s[k], np.abs(handle_ratios(placement)[k])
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
    h = route.length / n
    found = None
    for i in range(0, n, 256):
        checkpoint()
        heads = grid[i:min(i + 256, n) + 1]
        placement = place_chain(route, heads, d)
        try:
            ratios = handle_ratios(placement)
        except ChainError as error:
            raise ChainError(_at_time(str(error), heads, head_speed)) from None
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


def _at_time(message, heads, head_speed):
    """Rewrite 'at time index j' of a frame error as 'at t = X s'."""
    if message.startswith('at time index '):
        j, rest = message[len('at time index '):].split(' ', 1)
        return f'at t = {heads[int(j)] / head_speed:.6g} s {rest}'
    return message
