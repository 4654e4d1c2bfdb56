"""
The largest constant head speed on the turnaround path that keeps every handle under a limit.

Speeds scale with the head speed: with the head at path arc length s moving at v, handle k moves
at v * rho_k(s), where the speed ratio rho_k depends on the geometry only (exact, from the rigid
links: ``velocities.handle_speeds`` at unit head speed).  The contest window is in TIME,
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

rho is only piecewise smooth: it kinks whenever a handle crosses a joint of the path (spiral ->
arc -> arc -> spiral).  The grid (``grid_step`` in metres of head travel) finds the candidate
local maxima; every grid maximum within a Lipschitz band (twice the largest grid slope times
the step) of the best is refined by bounded Brent maximisation of max_k rho_k over its two
neighbouring grid cells, which converges on smooth maxima and on kinks alike; the window ends
are evaluated exactly.  Handles on one arc move at the same speed (a chord of a circle makes
equal angles with the tangents at its ends), so several handles can share the maximum: we
report the lowest index and list the others.

Memory.  The grid is placed ``GRID_CHUNK`` times at a time and only its envelope max_k rho_k
(one float per grid time) is kept: the refinement needs the envelope to find and rank the
candidate maxima, and it re-places the two cells around a candidate to see which handles come
near it.  The working memory is then that of one chunk (~240 B per handle and time at its
peak, ~28 MB) plus 16 B per grid time, whatever the window; a window of 400,000 grid times once
held 13 GB.  The refinement's placements (a few handles at a few dozen times) are kept for the
next window of the fixed point, which refines the same peaks.
The chunks and the refinement steps are checkpoints (``dragon_kinematics.interrupt``).
"""

from dataclasses import dataclass
import math

from dragon_kinematics import contest
from dragon_kinematics.arguments import positive, real
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import solve_chain
from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.roots import bounded_minimum, bracketed_root
from dragon_kinematics.scenarios import turnaround
from dragon_kinematics.velocities import handle_speeds
import numpy as np


#: Relative tolerance for handles that tie with the maximum ratio (exact ties in theory).
TIE_RTOL = 1e-9
#: Grid times placed at once (all handles): bounds the working memory (module docstring).
GRID_CHUNK = 512
#: Default spacing (m of head travel) of the candidate grid.
GRID_STEP_M = 0.5
#: The fixed point's first guess is speed_limit / GUESS_RATIO (``_fixed_point``); on the
#: contest's turnaround the fastest handle runs 1.6 times as fast as the head.
GUESS_RATIO = 2.0


@dataclass(frozen=True)
class HeadSpeedResult:
    """
    Maximum head speed on the turnaround path.

    head_speed (m/s); handle_index (0 = head front ... 223 = tail rear) that reaches the limit
    and time (s, at that head speed, t = 0 at the arc entry); max_speed_ratio = handle speed /
    head speed there; head_s (m) head arc length there; tied_handles: every handle within
    ``TIE_RTOL`` of the maximum at that moment; iterations of the fixed point.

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


def chunked_envelope(grid, taus):
    """Return max_k of ``grid(taus)`` (H, T) over the handles, GRID_CHUNK of taus at a time."""
    m = np.empty(taus.size)
    for i in range(0, taus.size, GRID_CHUNK):
        checkpoint()
        m[i:i + GRID_CHUNK] = grid(taus[i:i + GRID_CHUNK]).max(axis=0)
    return m


class _RatioField:
    """Speed ratios rho_k(tau) at unit head speed, tau = head travel (m) from the arc entry."""

    def __init__(self, scenario):
        self.scenario = scenario
        self.links = scenario.geometry.link_lengths()
        # The fixed point searches overlapping windows: a peak refined for one window is
        # refined the same way for the next, so its placements are remembered.
        self._frames, self._cells = {}, {}

    def grid(self, taus):
        """Return rho (H, T) on the unit-speed times taus (T,)."""
        return self.scenario.state(taus).speeds

    def envelope(self, taus):
        """Return max_k rho_k (T,) on taus (T,), placed GRID_CHUNK times at a time."""
        return chunked_envelope(self.grid, taus)

    def frame(self, tau, n_handles):
        """Return rho (n_handles,) of the first n_handles handles at one tau (remembered)."""
        key = (float(tau), int(n_handles))
        if key not in self._frames:
            s_head = np.atleast_1d(self.scenario.head_s(key[0]))
            s = solve_chain(self.scenario.path, s_head, self.links[:n_handles - 1])
            self._frames[key] = np.abs(handle_speeds(self.scenario.path, s, 1.0)[:, 0])
        return self._frames[key]

    def cell_max(self, taus, start, stop):
        """Return max over taus[start:stop] of each rho_k (H,), remembered per (start, stop)."""
        if (start, stop) not in self._cells:
            self._cells[start, stop] = self.grid(taus[start:stop]).max(axis=1)
        return self._cells[start, stop]


def _window_max(field, taus, envelope, lo, hi, step):
    """
    Max of rho over handles and tau in [lo, hi] (m): (value, tau, ratios at tau).

    Uses the grid (taus and the envelope max_k rho_k on them) for candidates and refines
    them; see the module docstring.
    """
    inside = np.flatnonzero((taus >= lo) & (taus <= hi))
    best = (-math.inf, None, None)

    def consider(tau, n_handles):
        nonlocal best
        r = field.frame(tau, n_handles)
        if r.max() > best[0]:
            best = (float(r.max()), float(tau), r)

    n_all = field.links.size + 1
    consider(lo, n_all)
    consider(hi, n_all)
    if inside.size == 0:
        return best
    m = envelope[inside]
    # Local slope of the envelope around each grid point (cells i-2 .. i+2), doubled for
    # safety: the envelope inside the two cells next to grid point i stays below m_i + bound_i.
    cell = np.abs(np.diff(m, prepend=m[0], append=m[-1])) / step
    local = np.max(np.stack([np.roll(cell, j) for j in (-2, -1, 0, 1, 2)]), axis=0)
    bound = 2.0 * local * step
    left = np.concatenate(([-math.inf], m[:-1]))
    right = np.concatenate((m[1:], [-math.inf]))
    peaks = np.flatnonzero((m >= left) & (m >= right))
    # Branch and bound: refine peaks by decreasing upper bound until none can beat the best.
    for p in peaks[np.argsort(-(m[peaks] + bound[peaks]), kind='stable')]:
        if m[p] + bound[p] <= best[0] * (1.0 + 1e-12):
            break
        checkpoint()
        i = inside[p]
        near = np.flatnonzero(field.cell_max(taus, max(i - 1, 0), min(i + 2, taus.size))
                              >= m[p] - bound[p])
        n_handles = max(int(near.max()) + 1, 2)
        a = max(taus[i] - step, lo)
        b = min(taus[i] + step, hi)
        consider(taus[i], n_all)
        if b > a:
            x, _ = bounded_minimum(lambda x: -field.frame(x, n_handles).max(), a, b,
                                   xatol=1e-11, max_iter=200)
            consider(x, n_all)
    return best


def max_head_speed(pitch: float = contest.TURNAROUND_PITCH_M,
                   turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                   speed_limit: float = contest.SPEED_LIMIT_M_S,
                   t_start: float = contest.TURNAROUND_WINDOW_S[0],
                   t_end: float = contest.TURNAROUND_WINDOW_S[1],
                   radius_ratio: float = contest.RADIUS_RATIO,
                   geometry: BenchGeometry = BenchGeometry(),
                   grid_step: float = GRID_STEP_M) -> HeadSpeedResult:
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
                          turnaround_radius=turnaround_radius, radius_ratio=radius_ratio)
    window_max = _WindowMax(_RatioField(scenario), speed_limit, t_start, t_end, grid_step)
    head_speed, (value, tau, ratios), iterations = _fixed_point(window_max, speed_limit)
    tied = np.flatnonzero(ratios >= value * (1.0 - TIE_RTOL))
    return HeadSpeedResult(head_speed=head_speed, handle_index=int(tied[0]),
                           time=tau / head_speed, max_speed_ratio=value,
                           head_s=float(scenario.head_s(tau)),
                           tied_handles=tuple(int(k) for k in tied),
                           iterations=iterations)


class _WindowMax:
    """
    The largest speed ratio M(v) over the window at head speed v, from one candidate grid.

    v <= speed_limit because the head itself has rho_0 = 1, so the grid (``grid_step`` m of
    head travel) spans the widest window needed, [speed_limit t_start, speed_limit t_end];
    the envelope max_k rho_k is placed on the grid times a window needs when it first needs
    them (NaN elsewhere).  ``__call__(v)`` returns ``_window_max`` over [v t_start, v t_end]:
    (value, tau, ratios at tau).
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
        return _window_max(self.field, self.taus, self.envelope, lo, hi, self.step)


def _fixed_point(window_max, speed_limit):
    """
    Solve v M(v) = speed_limit: (v, window_max(v), iterations) (module docstring).

    First from a guess, the window at v0 = limit / GUESS_RATIO: if v1 = limit / M(v0) has
    M(v1) = M(v0), v1 M(v1) = limit and v1 is the answer (the unique root of the increasing
    v M(v) - limit), found without placing the grid beyond v1's window.  Otherwise from the
    widest window: v1 = limit / M(limit) <= v*, and if the maximum of the narrower window at
    v1 is the same, v1 is the answer; otherwise f(v) = v M(v) - limit changes sign on
    [v1, limit] and is increasing and continuous, so a root finder finishes.
    """
    guess, _, _ = window_max(speed_limit / GUESS_RATIO)
    head_speed = speed_limit / guess
    best = window_max(head_speed)
    if abs(best[0] - guess) <= 1e-12 * guess:
        return head_speed, best, 1
    value, _, _ = window_max(speed_limit)
    head_speed = speed_limit / value
    best = window_max(head_speed)
    iterations = 1
    if abs(best[0] - value) > 1e-12 * value:
        memo = {}

        def excess(v):
            memo[v] = window_max(v)
            return v * memo[v][0] - speed_limit

        if excess(head_speed) < 0.0:
            head_speed = bracketed_root(excess, head_speed, speed_limit, xtol=1e-13,
                                        rtol=1e-15)
        iterations += len(memo)
        best = memo[head_speed] if head_speed in memo else window_max(head_speed)
    return head_speed, best, iterations
