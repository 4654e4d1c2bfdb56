"""
The paper's coarser checks rebuilt on our cores, to see which of its printed numbers they give.

The paper checks contacts on a time grid (its tables run on whole seconds) and, to save time,
each bench only against "the closest one".  ``first_grid_contact`` runs the coil-in on such a
grid with either check: every non-adjacent pair (``dragon_collision.frame_check``) or, per
bench, only the non-adjacent bench whose centre is nearest (``nearest_centre_overlaps``).
``grid_pitch_threshold`` is the minimal pitch those checks would accept.  A sampled check
can only miss contacts, never invent one, so its thresholds lie at or below the continuous
one.  Units: s, m.
"""

from dataclasses import dataclass
import math

from dragon_collision.frame_check import check_frame
from dragon_collision.rectangles import bench_rectangles
from dragon_collision.sat import sat_gap
from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError
from dragon_kinematics.scenarios import coil_in
from dragon_planner.line_search import bisection
import numpy as np
from scipy.spatial import cKDTree

__all__ = ['CHECKS', 'first_grid_contact', 'grid_feasible', 'grid_pitch_threshold',
           'GridContact', 'nearest_centre_overlaps', 'refused_above']

CHECKS = ('all_pairs', 'nearest_centre')
_CHUNK = 64   # frames placed per call (bounded memory, early stop soon after a contact)


def nearest_centre_overlaps(positions, geometry=BenchGeometry()):
    """
    Overlapping pairs when each bench is tested only against its nearest non-adjacent bench.

    positions: (H, 2) m, one frame; nearest by distance between bench centres.  Returns a
    sorted list of (a, b) bench pairs, a < b, whose rectangles overlap (SAT gap < 0).
    """
    rects = bench_rectangles(np.asarray(positions, dtype=float), geometry)
    centres = rects.center
    n = len(centres)
    k = min(n, 5)                      # self, two neighbours, then the nearest others
    _, index = cKDTree(centres).query(centres, k=k)
    own = np.arange(n)[:, None]
    far = np.abs(index - own) > 1
    if not far.any():
        return []
    first = np.where(far.any(axis=1), far.argmax(axis=1), -1)
    rows = np.flatnonzero(first >= 0)
    other = index[rows, first[rows]]
    gap = sat_gap(rects.take(rows), rects.take(other))
    hit = gap < 0.0
    return sorted({(int(min(a, b)), int(max(a, b))) for a, b in zip(rows[hit], other[hit])})


def _overlaps(positions, check, geometry):
    if check == 'all_pairs':
        found = check_frame(positions, geometry)
        return list(zip(found.bench_a.tolist(), found.bench_b.tolist()))
    return nearest_centre_overlaps(positions, geometry)


def _check_name(check):
    if check not in CHECKS:
        raise ValueError(f'unknown check {check!r}; expected one of {CHECKS}')


@dataclass(frozen=True)
class GridContact:
    """
    First grid time (s) with an overlap, or None; pairs: the overlapping (a, b) benches then.

    last_time: the last grid time checked (s); t_end: end of the window (s, default when the
    head reaches the spiral centre); stopped: why the scan ended ('contact', 'end of window',
    or the placement error near the spiral centre).
    """

    step: float
    check: str
    time: object
    pairs: tuple
    last_time: float
    t_end: float
    stopped: str


def first_grid_contact(step=1.0, check='all_pairs', pitch=contest.COIL_IN_PITCH_M,
                       geometry=BenchGeometry(), t_end=None):
    """
    Scan the coil-in at t = 0, step, 2 step, ... (s) for the first frame with an overlap.

    Runs until ``t_end`` (default: the head reaches the spiral centre) or until the chain can
    no longer be placed.  ``check``: 'all_pairs' or 'nearest_centre'.
    """
    _check_name(check)
    if not (math.isfinite(step) and step > 0.0):
        raise ValueError(f'step must be finite and positive, got {step!r}')
    scenario = coil_in(pitch=pitch, geometry=geometry, theta0=contest.COIL_IN_THETA0_RAD)
    t_max = ((scenario.route.s_max - scenario.s_head0) / scenario.head_speed
             if t_end is None else float(t_end))
    times = np.arange(0.0, t_max, step)
    last = None
    for start in range(0, len(times), _CHUNK):
        chunk = times[start:start + _CHUNK]
        try:
            positions = scenario.state(chunk).positions
        except ChainError:
            positions = None
        if positions is None:      # near the centre: place frame by frame up to the failure
            for t in chunk:
                try:
                    frame = scenario.state(np.array([t])).positions[:, 0]
                except ChainError as error:
                    return GridContact(step, check, None, (), last, t_max,
                                       'chain: %s' % error)
                pairs = _overlaps(frame, check, geometry)
                if pairs:
                    return GridContact(step, check, float(t), tuple(pairs), float(t), t_max,
                                       'contact')
                last = float(t)
            continue
        for i, t in enumerate(chunk):
            pairs = _overlaps(positions[:, i], check, geometry)
            if pairs:
                return GridContact(step, check, float(t), tuple(pairs), float(t), t_max,
                                   'contact')
            last = float(t)
    return GridContact(step, check, None, (), last, t_max, 'end of window')


def grid_feasible(pitch, step=1.0, check='all_pairs',
                  turnaround_radius=contest.TURNAROUND_RADIUS_M, geometry=BenchGeometry()):
    """Tell whether no overlap is seen at t = 0, step, ... and when the head reaches r = R."""
    from dragon_planner.pitch_margin import coil_in_duration
    _check_name(check)
    duration = coil_in_duration(pitch, turnaround_radius)
    times = np.append(np.arange(0.0, duration, step), duration)
    scenario = coil_in(pitch=pitch, geometry=geometry, theta0=contest.COIL_IN_THETA0_RAD)
    for start in range(0, len(times), _CHUNK):
        positions = scenario.state(times[start:start + _CHUNK]).positions
        for i in range(positions.shape[1]):
            if _overlaps(positions[:, i], check, geometry):
                return False
    return True


def grid_pitch_threshold(feasible_pitch, step=1.0, check='all_pairs', tolerance=1e-6,
                         turnaround_radius=contest.TURNAROUND_RADIUS_M, geometry=BenchGeometry(),
                         first_step=1e-4):
    """
    Minimal pitch (m) the grid check accepts, below ``feasible_pitch`` (one it accepts).

    Steps down from ``feasible_pitch`` by doubling steps until a pitch is refused, then
    bisects that bracket to ``tolerance``; assumes the grid check is monotone in the pitch
    between them (a sampled check need not be everywhere).  Returns (lower, upper) m.
    The bisection is the planner's (``dragon_planner.line_search.bisection``).
    """
    def ok(p):
        return grid_feasible(p, step, check, turnaround_radius, geometry)
    upper, delta = float(feasible_pitch), float(first_step)
    if not ok(upper):
        raise ValueError(f'the grid check refuses the starting pitch {upper}')
    lower = upper - delta
    while ok(lower):
        upper, delta = lower, 2.0 * delta
        lower = upper - delta
        if lower <= 0.0:
            raise ValueError('the grid check accepts every pitch down to 0')
    found = bisection(ok, lower, upper, tolerance)
    return found.lower, found.upper


def refused_above(upper, step=1.0, check='all_pairs', count=10, spacing=1e-4,
                  turnaround_radius=contest.TURNAROUND_RADIUS_M, geometry=BenchGeometry()):
    """Pitches (m) of the grid upper + spacing, ..., upper + count * spacing the check refuses."""
    grid = float(upper) + spacing * np.arange(1, count + 1)
    return [float(p) for p in grid
            if not grid_feasible(float(p), step, check, turnaround_radius, geometry)]
