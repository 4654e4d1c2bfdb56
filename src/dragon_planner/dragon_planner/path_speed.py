"""
The fastest constant head speed along a route that keeps every handle under a speed limit.

Problem 5 of the contest on a path of your own (``dragon_kinematics.route``). With the head at
arc length s moving at v, handle k moves at v rho_k(s), the speed ratio rho_k exact from the
rigid links at unit head speed (``route_chain.handle_ratios``). The window is the whole route
in arc length, s in [0, length], whatever v, so the answer is limit / M with
M = max over handles and s of |rho_k(s)|: no fixed point is needed (the contest's window is in
time, ``head_speed``). M is found much as there: a grid in head travel for candidate maxima
(the grid maxima within a Lipschitz band of the best, by decreasing bound), each refined over
its two grid cells. On a route rho also jumps wherever a handle crosses a corner, and the
supremum is often a one-sided limit at such a jump (a handle speeding up until the handle in
front turns the corner), which Brent's method does not find: each candidate's cells are
sampled 16 times more finely, the best sample refined by Brent over its neighbours and by
bisection towards a jump on either side (keeping the half whose end is not lower), to 1e-11 m
of head travel. Lengths m, speeds m/s.
"""

from dataclasses import dataclass
import math

from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.roots import bounded_minimum
from dragon_kinematics.route_chain import check_followable, handle_ratios, place_on_route
import numpy as np

from .head_speed import chunked_envelope, GRID_STEP_M, TIE_RTOL

__all__ = ['max_head_speed_on_route', 'RouteSpeedResult']

#: Most grid points of the candidate grid (a coarser grid on a very long route).
MAX_GRID = 50000


@dataclass(frozen=True)
class RouteSpeedResult:
    """
    The maximum head speed along a route.

    head_speed (m/s); handle_index (0 = head front) that reaches the limit; head_s (m): where
    the head is then; max_speed_ratio: that handle's speed / head speed there; tied_handles:
    every handle within ``TIE_RTOL`` of the maximum at that moment.

    Along a straight line every handle moves at the head's speed: the answer is the limit.

    >>> from dragon_kinematics.route import Route
    >>> line = Route.from_points([(0.0, 0.0), (20.0, 0.0)])
    >>> result = max_head_speed_on_route(line, 2.0, BenchGeometry(n_benches=4))
    >>> result.head_speed, result.max_speed_ratio, result.tied_handles
    (2.0, 1.0, (0, 1, 2, 3, 4))
    """

    head_speed: float
    handle_index: int
    head_s: float
    max_speed_ratio: float
    tied_handles: tuple


class _RouteRatios:
    """|rho_k(s)| at unit head speed on a route; the interface ``head_speed._window_max`` uses."""

    def __init__(self, route, links):
        self.route, self.links = route, links

    def grid(self, taus):
        """Return |rho| (H, T) with the head at taus (T,) m."""
        placement = place_on_route(self.route, taus, self.links)
        return np.abs(handle_ratios(self.route, placement))

    def envelope(self, taus):
        """Return max_k |rho_k| (T,) on taus (T,), placed GRID_CHUNK heads at a time."""
        return chunked_envelope(self.grid, taus)

    def frame(self, tau, n_handles):
        """Return |rho| (n_handles,) of the first n_handles handles with the head at tau."""
        placement = place_on_route(self.route, [float(tau)], self.links[:n_handles - 1])
        return np.abs(handle_ratios(self.route, placement)[:, 0])


class _Best:
    """The largest ratio seen so far: (value, head s, ratios of all handles there)."""

    def __init__(self, field):
        self.field, self.value, self.tau, self.ratios = field, -math.inf, None, None
        self.n_all = field.links.size + 1

    def consider(self, tau, n_handles=None):
        """Evaluate the first n_handles (all) at tau; keep it if best; return its max."""
        r = self.field.frame(tau, n_handles or self.n_all)
        if r.max() > self.value:
            r_all = r if r.size == self.n_all else self.field.frame(tau, self.n_all)
            self.value, self.tau, self.ratios = float(r.max()), float(tau), r_all
        return float(r.max())


def _towards_jump(best, lo, hi, keep_lo, n_handles, iterations=48):
    """Bisect [lo, hi] towards a jump, keeping the end ``keep_lo`` (True: lo) not lower."""
    v_keep = best.consider(lo if keep_lo else hi, n_handles)
    for _ in range(iterations):
        if hi - lo <= 1e-11:
            break
        mid = 0.5 * (lo + hi)
        v = best.consider(mid, n_handles)
        if v >= v_keep:
            v_keep = v
            lo, hi = (mid, hi) if keep_lo else (lo, mid)
        else:
            lo, hi = (lo, mid) if keep_lo else (mid, hi)


def _refine(best, a, b, n_handles):
    """Refine the largest ratio on [a, b] (module docstring)."""
    checkpoint()
    xs = np.linspace(a, b, 17)
    values = best.field.grid(xs)[:n_handles].max(axis=0)
    j = int(np.argmax(values))
    left, right = xs[max(j - 1, 0)], xs[min(j + 1, xs.size - 1)]
    best.consider(xs[j])
    if right > left:
        x, _ = bounded_minimum(lambda x: -best.field.frame(x, n_handles).max(), left, right,
                               xatol=1e-11, max_iter=200)
        best.consider(x, n_handles)
    if right > xs[j]:
        _towards_jump(best, xs[j], right, True, n_handles)
    if xs[j] > left:
        _towards_jump(best, left, xs[j], False, n_handles)


def _route_max(field, taus, envelope, step):
    """Return (value, head s, ratios there) of the largest |rho| over the grid's span."""
    best = _Best(field)
    best.consider(taus[0])
    best.consider(taus[-1])
    m = envelope
    cell = np.abs(np.diff(m, prepend=m[0], append=m[-1])) / step
    local = np.max(np.stack([np.roll(cell, j) for j in (-2, -1, 0, 1, 2)]), axis=0)
    bound = 2.0 * local * step
    left = np.concatenate(([-math.inf], m[:-1]))
    right = np.concatenate((m[1:], [-math.inf]))
    peaks = np.flatnonzero((m >= left) & (m >= right))
    for p in peaks[np.argsort(-(m[peaks] + bound[peaks]), kind='stable')]:
        if m[p] + bound[p] <= best.value * (1.0 + 1e-12):
            break
        checkpoint()
        cells = slice(max(p - 1, 0), min(p + 2, taus.size))
        near = np.flatnonzero(field.grid(taus[cells]).max(axis=1) >= m[p] - bound[p])
        n_handles = max(int(near.max()) + 1, 2)
        _refine(best, taus[max(p - 1, 0)], taus[min(p + 1, taus.size - 1)], n_handles)
    return best.value, best.tau, best.ratios


def max_head_speed_on_route(route, speed_limit, geometry=BenchGeometry(), grid_step=None,
                            check=True) -> RouteSpeedResult:
    """
    Return the largest constant head speed along ``route`` with every handle at most the limit.

    Handle speeds are proportional to the head speed, so the answer is the limit over the
    largest handle-to-head speed ratio met while the head goes from the route's first point
    to its last (module docstring).

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The path.
    speed_limit : float
        Largest speed (m/s) allowed for any handle.
    geometry : BenchGeometry
        The benches.
    grid_step : float, optional
        Spacing (m of head travel) of the candidate grid: by default the smallest of 0.5 m, a
        quarter of the shortest link and half the shortest piece, but no finer than
        length / ``MAX_GRID``.
    check : bool
        Refuse a route the chain cannot follow first (a leaping handle has no finite speed;
        ``route_chain.check_followable``).

    Returns
    -------
    RouteSpeedResult
        The speed, the handle that reaches the limit, where the head is then.

    Raises
    ------
    ValueError
        A bad limit, geometry or grid step.
    RouteError
        A turn the chain cannot follow ('at t = X s handle k: ...', X at unit head speed).

    Examples
    --------
    A quarter circle of radius 3 m, then a straight: on the circle every handle moves at the
    head's speed (equal chord angles), but a handle still on the circle behind one on the
    straight moves faster, most when the head is 5.633 m along (handles 1 and 2 then both on
    the circle, tied; checked against finite differences in test_path_speed.py):

    >>> import math
    >>> from dragon_kinematics.route import ArcSpec, LineSpec, Route
    >>> bend = Route.from_pieces([ArcSpec((0.0, 3.0), 3.0, -math.pi / 2, math.pi / 2),
    ...                           LineSpec((3.0, 3.0), (3.0, 23.0))])
    >>> result = max_head_speed_on_route(bend, 1.0, BenchGeometry(n_benches=3))
    >>> round(result.head_speed, 6), result.tied_handles, round(result.head_s, 3)
    (0.928403, (1, 2), 5.633)

    """
    speed_limit = positive('speed_limit', speed_limit)
    links = geometry.validate().link_lengths()
    if check:
        check_followable(route, links, 1.0)
    if grid_step is None:
        grid_step = min(GRID_STEP_M, float(links.min()) / 4.0,
                        0.5 * float(route.piece_lengths.min()))
        grid_step = max(grid_step, route.length / MAX_GRID)
    grid_step = positive('grid_step', grid_step)
    n = max(int(math.ceil(route.length / grid_step)), 1)
    taus = np.linspace(0.0, route.length, n + 1)
    field = _RouteRatios(route, links)
    value, tau, ratios = _route_max(field, taus, field.envelope(taus), route.length / n)
    tied = np.flatnonzero(ratios >= value * (1.0 - TIE_RTOL))
    return RouteSpeedResult(head_speed=speed_limit / value, handle_index=int(tied[0]),
                            head_s=tau, max_speed_ratio=value,
                            tied_handles=tuple(int(k) for k in tied))
