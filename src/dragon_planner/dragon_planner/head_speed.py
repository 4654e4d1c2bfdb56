"""
The largest constant head speed that keeps every handle under a limit: the turnaround, or a path.

Speeds scale with the head speed: with the head at path arc length s moving at v, handle k moves
at v * rho_k(s), where the speed ratio rho_k depends on the geometry only (exact, from the rigid
links: ``Scenario.placement`` at unit head speed).  The contest window is in TIME,
t in [t_start, t_end] (t = 0 when the head enters the first arc), so at head speed v the head
covers s in [v * t_start, v * t_end] (s = 0 at the arc entry) and the condition is

    v * M(v) <= limit,   M(v) = max { rho_k(s) : all handles k, s in [v t_start, v t_end] }.

M is continuous and non-decreasing in v (the window only grows), so f(v) = v M(v) is strictly
increasing and the answer is its unique solution of f(v) = limit, i.e. the fixed point
v = limit / M(v).  Since rho_0 = 1, v <= limit, so one grid over the widest window
[limit * t_start, limit * t_end] serves every candidate v; its times are placed when a
window first needs them.  We try the fixed point from a guess (v = limit / 2), then, if that
does not settle, from v = limit, safeguarded by bisection on f; when the argmax lies inside
the window (the contest case) M is locally constant and the guess settles after two windows,
placing the grid only over the final window (500 of the 801 contest grid times).

The largest ratio over a window is found on a grid in head travel (``grid_step`` m), its
candidates refined (``ratio_search``). Handles on one arc move at the same speed (a chord of a
circle makes equal angles with the tangents at its ends), so several handles can share the
maximum: we report the lowest index and list the others.

On a path of your own (``max_head_speed_on_route``, problem 5 there) the window is the whole
route in arc length, s in [0, length] whatever v, so M does not depend on v and no fixed point
is needed: the same search, once.
"""

from dataclasses import dataclass
import math

from dragon_collision.route_contact import route_search_estimate
from dragon_kinematics import contest
from dragon_kinematics.arguments import positive, real
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.followability import check_followable
from dragon_kinematics.request_budget import Estimate, PLACEMENT_BYTES
from dragon_kinematics.roots import bracketed_root
from dragon_kinematics.scenarios import route_scenario, turnaround
import numpy as np

from .ratio_search import GRID_CHUNK, RatioField, window_max

__all__ = ['GRID_CHUNK', 'max_head_speed', 'max_head_speed_estimate', 'max_head_speed_on_route',
           'path_head_speed_estimate']


#: Relative tolerance for handles that tie with the maximum ratio (exact ties in theory).
TIE_RTOL = 1e-9
#: Default spacing (m of head travel) of the candidate grid.
GRID_STEP_M = 0.5
#: The fixed point's first guess is speed_limit / GUESS_RATIO (``_fixed_point``); on the
#: contest's turnaround the fastest handle runs 1.6 times as fast as the head.
GUESS_RATIO = 2.0
#: Most grid points of a path's candidate grid (a coarser grid on a very long route).
MAX_GRID = 50000
#: Frames of the whole chain the fixed point's refinement places, for the request budgets
#: (ends, candidate peaks and their Brent steps: ~100 seen, 200 allowed).
REFINE_FRAMES = 200


@dataclass(frozen=True)
class HeadSpeedResult:
    """
    Maximum head speed on the turnaround or along a path.

    head_speed (m/s); handle_index (0 = head front ... 223 = tail rear) that reaches the limit
    and time (s, at that head speed: t = 0 at the arc entry, or at the path's start);
    max_speed_ratio = handle speed / head speed there; head_s (m) head travel from t = 0
    there; tied_handles: every handle within ``TIE_RTOL`` of the maximum at that moment;
    iterations of the fixed point (1 on a path).

    The contest's problem 5: at the answer the fastest handle runs at the 2 m/s limit, and
    handles 3 to 7, all on the same arc then, share that speed (equal chord angles):

    >>> result = max_head_speed()
    >>> round(result.head_speed * result.max_speed_ratio, 12), result.tied_handles
    (2.0, (3, 4, 5, 6, 7))
    """

    head_speed: float
    handle_index: int
    time: float
    max_speed_ratio: float
    head_s: float
    tied_handles: tuple
    iterations: int


def max_head_speed(pitch: float = contest.TURNAROUND_PITCH_M,
                   turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                   speed_limit: float = contest.SPEED_LIMIT_M_S,
                   t_start: float = contest.TURNAROUND_WINDOW_S[0],
                   t_end: float = contest.TURNAROUND_WINDOW_S[1],
                   radius_ratio: float = contest.RADIUS_RATIO,
                   geometry: BenchGeometry = BenchGeometry(),
                   grid_step: float = GRID_STEP_M, shape=None) -> HeadSpeedResult:
    """
    Return the largest constant head speed (m/s) with every handle at most ``speed_limit``.

    Handle speeds are proportional to the head speed, so the answer is the speed limit over
    the largest handle-to-head speed ratio met in the window (the window is in time, so it
    shrinks in head travel as the speed grows: a fixed point). Accurate to ~1e-10 m/s.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius (m) of the circle where the head leaves the coil-in spiral onto the S-curve.
    speed_limit : float
        Largest speed (m/s) allowed for any handle.
    t_start, t_end : float
        The time window (s; t = 0 when the head enters the S-curve).
    radius_ratio : float
        R1 / R2 of the S-curve's arcs.
    geometry : BenchGeometry
        The benches.
    grid_step : float
        Spacing (m of head travel) of the candidate grid the maxima are refined from.
    shape : TurnaroundShape, optional
        The turnaround's arcs (default: two, of ``radius_ratio``, entering at
        ``turnaround_radius``).

    Returns
    -------
    HeadSpeedResult
        The speed, the handle that reaches the limit, when, and the handles tied with it.

    Raises
    ------
    ValueError
        Non-finite or non-positive inputs, an empty window, or an S-curve that does not fit.

    Examples
    --------
    The contest's problem 5 (checked against an mpmath chain in test_head_speed.py):

    >>> result = max_head_speed()
    >>> round(result.head_speed, 6), result.handle_index
    (1.246266, 3)

    """
    speed_limit = positive('speed_limit', speed_limit)
    t_start, t_end = real('t_start', t_start), real('t_end', t_end)
    grid_step = positive('grid_step', grid_step)
    if not t_start < t_end:
        raise ValueError(f'empty or inverted time window [{t_start!r}, {t_end!r}]')
    scenario = turnaround(pitch=pitch, head_speed=1.0, geometry=geometry,
                          turnaround_radius=turnaround_radius, radius_ratio=radius_ratio,
                          shape=shape)
    at_speed = _WindowMax(RatioField(scenario), speed_limit, t_start, t_end, grid_step)
    return _result(*_fixed_point(at_speed, speed_limit))


def _result(head_speed, best, iterations):
    """Return the HeadSpeedResult of a speed and its (value, tau, ratios at tau)."""
    value, tau, ratios = best
    tied = np.flatnonzero(ratios >= value * (1.0 - TIE_RTOL))
    return HeadSpeedResult(head_speed=head_speed, handle_index=int(tied[0]),
                           time=tau / head_speed, max_speed_ratio=value, head_s=float(tau),
                           tied_handles=tuple(int(k) for k in tied), iterations=iterations)


class _WindowMax:
    """
    The largest speed ratio M(v) over the window at head speed v, from one candidate grid.

    v <= speed_limit because the head itself has rho_0 = 1, so the grid (``grid_step`` m of
    head travel) spans the widest window needed, [speed_limit t_start, speed_limit t_end];
    the envelope max_k rho_k is placed on the grid times a window needs when it first needs
    them (NaN elsewhere).  ``__call__(v)`` returns ``ratio_search.window_max`` over
    [v t_start, v t_end]: (value, tau, ratios at tau).
    """

    def __init__(self, field, speed_limit, t_start, t_end, grid_step):
        lo_all, hi_all = speed_limit * t_start, speed_limit * t_end
        n = max(int(math.ceil((hi_all - lo_all) / grid_step)), 1)
        self.field, self.t_start, self.t_end = field, t_start, t_end
        self.taus = np.linspace(lo_all, hi_all, n + 1)
        self.step = (hi_all - lo_all) / n
        self.envelope = np.full(self.taus.size, np.nan)

    def __call__(self, v):
        lo, hi = v * self.t_start, v * self.t_end
        missing = np.flatnonzero((self.taus >= lo) & (self.taus <= hi)
                                 & np.isnan(self.envelope))
        if missing.size:
            self.envelope[missing] = self.field.envelope(self.taus[missing])
        return window_max(self.field, self.taus, self.envelope, lo, hi, self.step)


def _fixed_point(at_speed, speed_limit):
    """
    Solve v M(v) = speed_limit: (v, at_speed(v), iterations) (module docstring).

    First from a guess, the window at v0 = limit / GUESS_RATIO: if v1 = limit / M(v0) has
    M(v1) = M(v0), v1 M(v1) = limit and v1 is the answer (the unique root of the increasing
    v M(v) - limit), found without placing the grid beyond v1's window.  Otherwise from the
    widest window: v1 = limit / M(limit) <= v*, and if the maximum of the narrower window at
    v1 is the same, v1 is the answer; otherwise f(v) = v M(v) - limit changes sign on
    [v1, limit] and is increasing and continuous, so a root finder finishes.
    """
    guess, _, _ = at_speed(speed_limit / GUESS_RATIO)
    head_speed = speed_limit / guess
    best = at_speed(head_speed)
    if abs(best[0] - guess) <= 1e-12 * guess:
        return head_speed, best, 1
    value, _, _ = at_speed(speed_limit)
    head_speed = speed_limit / value
    best = at_speed(head_speed)
    iterations = 1
    if abs(best[0] - value) > 1e-12 * value:
        memo = {}

        def excess(v):
            memo[v] = at_speed(v)
            return v * memo[v][0] - speed_limit

        if excess(head_speed) < 0.0:
            head_speed = bracketed_root(excess, head_speed, speed_limit, xtol=1e-13,
                                        rtol=1e-15)
        iterations += len(memo)
        best = memo[head_speed] if head_speed in memo else at_speed(head_speed)
    return head_speed, best, iterations


def max_head_speed_on_route(route, speed_limit, geometry=BenchGeometry(), grid_step=None,
                            check=True) -> HeadSpeedResult:
    """
    Return the largest constant head speed along ``route`` with every handle at most the limit.

    Handle speeds are proportional to the head speed, so the answer is the limit over the
    largest handle-to-head speed ratio met while the head goes from the route's first point
    to its last (module docstring): the same search as the turnaround's, on a window that does
    not depend on the speed.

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
        ``dragon_kinematics.followability.check_followable``).

    Returns
    -------
    HeadSpeedResult
        The speed, the handle that reaches the limit, where the head is then (head_s, m of
        the path).

    Raises
    ------
    ValueError
        A bad limit, geometry or grid step.
    ChainError
        A turn the chain cannot follow ('at t = X s handle k: ...', X at unit head speed).

    Examples
    --------
    A quarter circle of radius 3 m, then a straight: on the circle every handle moves at the
    head's speed (equal chord angles), but a handle still on the circle behind one on the
    straight moves faster, most when the head is 5.633 m along (handles 1 and 2 then both on
    the circle, tied; checked against finite differences in test_head_speed.py):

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
    field = RatioField(route_scenario(route, 1.0, geometry))
    best = window_max(field, taus, field.envelope(taus), 0.0, route.length, route.length / n)
    return _result(speed_limit / best[0], best, 1)


def max_head_speed_estimate(request):
    """
    Estimate what ``max_head_speed`` costs for ``request``, before it runs.

    The candidate grid, exactly: ceil(speed_limit (t_end - t_start) / ``GRID_STEP_M``) + 1
    head positions (the widest window) x every handle, plus the refinement's allowance
    (``REFINE_FRAMES`` frames of the whole chain); memory: one chunk of the grid being placed
    (``GRID_CHUNK`` times x handles x ``PLACEMENT_BYTES``) and 16 B per grid time.

    >>> from types import SimpleNamespace
    >>> contest_window = SimpleNamespace(speed_limit=2.0, t_start=-100.0, t_end=100.0,
    ...                                  geometry=BenchGeometry())
    >>> max_head_speed_estimate(contest_window).what
    'a grid of 801 head positions (400 m of head travel at 0.5 m) x 224 handles'

    Parameters
    ----------
    request : planner_requests.MaxHeadSpeedRequest
        The checked request (any object with its ``speed_limit``, ``t_start``, ``t_end`` and
        ``geometry``).

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Its work in placements, its peak memory, and how to ask for less.

    """
    travel = request.speed_limit * (request.t_end - request.t_start)
    n_times = max(int(math.ceil(travel / GRID_STEP_M)), 1) + 1
    h = request.geometry.n_handles
    return Estimate(
        (n_times + REFINE_FRAMES) * h,
        min(n_times, GRID_CHUNK) * h * PLACEMENT_BYTES + 16.0 * n_times,
        'a grid of %d head positions (%.4g m of head travel at 0.5 m) x %d handles'
        % (n_times, travel, h),
        'lower speed_limit or narrow the window [t_start, t_end] (the grid spans speed_limit '
        'x (t_end - t_start) of head travel)')


def path_head_speed_estimate(request):
    """
    Estimate what ``max_head_speed_on_route`` costs on the request's route, before it runs.

    The followability proof and the candidate grid (at most ``MAX_GRID`` head positions, plus
    ``REFINE_FRAMES``) x every handle, as ``dragon_collision.route_contact.route_search_estimate``
    prices them.

    Parameters
    ----------
    request : planner_requests.PathHeadSpeedRequest
        The checked request (any object with its ``route`` and ``geometry``).

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Its work in placements, its peak memory, and how to ask for less.

    """
    return route_search_estimate(request, float(MAX_GRID + REFINE_FRAMES), 1.0,
                                 'a grid of at most %d head positions x {handles} handles'
                                 % MAX_GRID)
