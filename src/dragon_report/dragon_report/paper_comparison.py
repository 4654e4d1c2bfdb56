"""
Every printed number of the source paper that our computation answers, beside ours.

``compute(...)`` returns a ``PaperComparison``: our answers (coil-in limit, minimal pitch,
S-curve, exact speeds), what the paper's coarser methods give when run on our cores
(``paper_methods``), Tables 1 and 2 cell by cell (``paper_tables_check``) and Table 3.
``paper_markdown`` formats it for summary.md and docs/paper_comparison.md (written by
``python -m dragon_report.paper_markdown docs/paper_comparison.md``).  Pure: no rclpy.
Units: s, m, m/s, rad.
"""

from dataclasses import dataclass
import math
import time

from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in
from dragon_kinematics.turnaround_shape import turnaround_curve, TurnaroundShape
import numpy as np
from scipy.optimize import brentq

from . import paper_methods, paper_tables_check, paper_values

__all__ = ['compute', 'GOLDEN_TOLERANCES', 'PaperComparison', 'speed_deviation']

#: Stopping widths (m) tried for the improved golden section on our exact check.
GOLDEN_TOLERANCES = (1e-2, 5e-3, 1e-3)
#: Width (m) of our minimal-pitch searches' final bracket.
PITCH_TOLERANCE = 1e-6
#: Spacing (m) of the pitch grid around our minimal pitch (``PaperComparison.pitch_grid``).
PITCH_GRID_M = 1e-4


@dataclass(frozen=True)
class PaperComparison:
    """
    Our side of every comparison (see the module docstring); None where not computed.

    contact: (time s, bench a, bench b); grid_all / grid_nearest: ``GridContact`` on a 1 s
    grid; at_checked_moment: (least clearance m, (a, b)) at the moment of the paper's Figures
    2 and 3 (claim 'checked_moment_s'); pitch: our minimal pitch (m); end_only: minimal pitch
    with the end-only check; pitch_grid: (refused, accepted) pitches of a ``PITCH_GRID_M``
    pitch grid around ours (None if ``pitch`` is not our check's threshold); grid_pitch:
    {check: (lower, upper, refused above)} for the 1 s time grid; golden: {tolerance m: answer
    m} from ``golden_bracket`` (m), the planner's default bracket;
    claimed_pitch_margin: least clearance (m) of the paper's minimal pitch (claim
    'min_pitch_m') until the circle; claimed_pitch_contact_radius: head radius (m) at that
    pitch's first contact; curve: the contest S-curve; shortest: (entry radius m, length m) of
    the shortest followable S-curve; entry_for_ga_total: entry radius (m) whose S-curve is as
    long as the paper's GA total (claim 'ga_total_m'); speed: ``speed_deviation`` dict;
    table1, table2.
    """

    contact: tuple
    grid_all: object
    grid_nearest: object
    at_checked_moment: tuple
    pitch: float
    end_only: object
    pitch_grid: tuple
    grid_pitch: object
    golden: object
    golden_bracket: object
    claimed_pitch_margin: object
    claimed_pitch_contact_radius: object
    curve: object
    shortest: object
    entry_for_ga_total: float
    speed: dict
    table1: object
    table2: object
    seconds: float


def speed_deviation(geometry=BenchGeometry(), limit=None):
    """
    How far the handles' exact speeds fall below the head's over the coil-in, t in [0, 300] s.

    Returns max_deficit (m/s, 1 - slowest speed), its handle and time (s, 1 s grid);
    crossing: first time (s) any handle is more than ``limit`` (m/s; default the paper's
    bound, claim 'speed_deviation_m_s') below the head; max_adjacent: largest speed difference
    of consecutive handles (m/s);
    paper_table_deficit: 1 - the smallest speed of the paper's own Table 2.
    """
    limit = paper_values.claim('speed_deviation_m_s').value if limit is None else limit
    scenario = coil_in(geometry=geometry)
    times = np.arange(contest.COIL_IN_WINDOW_S[0], contest.COIL_IN_WINDOW_S[1] + 0.5)
    speeds = scenario.state(times).speeds
    deficit = contest.HEAD_SPEED_M_S - speeds
    k, i = np.unravel_index(int(deficit.argmax()), deficit.shape)

    def over(t):
        return float(contest.HEAD_SPEED_M_S - scenario.state(np.array([t])).speeds.min()) - limit
    crossing = None
    late = np.flatnonzero(deficit.max(axis=0) > limit)
    if len(late):
        j = int(late[0])
        crossing = brentq(over, times[j - 1], times[j], xtol=1e-9) if j > 0 else times[0]
    table = np.array(paper_values.tables()[2].values(), dtype=float)[:, 1:]
    return {'limit': limit, 'max_deficit': float(deficit.max()), 'handle': int(k),
            'time': float(times[i]), 'crossing': crossing,
            'max_adjacent': float(np.abs(np.diff(speeds, axis=0)).max()),
            'paper_table_deficit': float(contest.HEAD_SPEED_M_S - table.min())}


def _least_at(t, geometry):
    from dragon_collision.frame_check import check_frame
    frame = coil_in(geometry=geometry).state(np.array([t])).positions[:, 0]
    found = check_frame(frame, geometry)
    return float(found.min_clearance), tuple(int(v) for v in found.min_pair)


def _pitch_side(pitch, radius, geometry, full):
    from dragon_collision.contact_search import coil_in_limit
    from dragon_planner import line_search
    from dragon_planner.pitch_margin import pitch_feasibility, pitch_margin
    from dragon_planner.pitch_search import DEFAULT_BRACKET
    grid = PITCH_GRID_M
    accepted = math.ceil(pitch / grid) * grid
    refused, accepted = round(accepted - grid, 4), round(accepted, 4)
    # None when ``pitch`` is not our check's threshold (a caller's stand-in predicate)
    pitch_grid = None
    if (not pitch_feasibility(refused, radius, geometry).feasible
            and pitch_feasibility(accepted, radius, geometry).feasible):
        pitch_grid = (refused, accepted)
    if not full:
        return pitch_grid, None, None, None, None, None
    grid_pitch = {}
    for check in paper_methods.CHECKS:
        lower, upper = paper_methods.grid_pitch_threshold(accepted, 1.0, check,
                                                          turnaround_radius=radius,
                                                          geometry=geometry)
        grid_pitch[check] = (lower, upper, paper_methods.refused_above(
            upper, 1.0, check, turnaround_radius=radius, geometry=geometry))
    cache = line_search.MonotoneCache(
        lambda p: pitch_feasibility(p, radius, geometry, earliest=False).feasible)
    golden = {tol: line_search.improved_golden_section(cache, *DEFAULT_BRACKET, tol).answer
              for tol in GOLDEN_TOLERANCES}
    claimed = paper_values.claim('min_pitch_m').value
    margin = pitch_margin(claimed, radius, geometry).value
    event = coil_in_limit(pitch=claimed, geometry=geometry)
    head = coil_in(pitch=claimed, geometry=geometry).state(np.array([event.time]))
    radius_hit = float(np.hypot(*head.positions[0, 0]))
    return pitch_grid, grid_pitch, golden, DEFAULT_BRACKET, margin, radius_hit


def compute(contact=None, pitch=None, end_only=None, full=True, geometry=BenchGeometry()):
    """
    Compute every comparison, reusing answers already computed where given.

    ``contact`` (time s, bench a, bench b), ``pitch``, ``end_only`` (m): None = computed here.

    ``full=False`` leaves out the slow searches (the paper's checks as pitch predicates, the
    golden-section tolerances, the shortest followable S-curve): about 1 s instead of ~30 s.
    """
    started = time.monotonic()
    radius = contest.TURNAROUND_RADIUS_M
    if contact is None:
        from dragon_collision.contact_search import coil_in_limit
        event = coil_in_limit(geometry=geometry)
        contact = (float(event.time), int(event.bench_a), int(event.bench_b))
    if pitch is None:
        from dragon_planner.pitch_search import search_pitch
        pitch = search_pitch(tolerance=PITCH_TOLERANCE, geometry=geometry).pitch
    if end_only is None and full:
        from dragon_planner.pitch_search import search_pitch
        end_only = search_pitch(tolerance=PITCH_TOLERANCE, geometry=geometry,
                                check='end_only').pitch
    pitch_grid, grid_pitch, golden, golden_bracket, margin, radius_hit = _pitch_side(
        pitch, radius, geometry, full)

    def curve_entering(r):
        return turnaround_curve(contest.TURNAROUND_PITCH_M,
                                TurnaroundShape(r, (contest.RADIUS_RATIO,)))

    curve = curve_entering(radius)
    shortest = None
    if full:
        from dragon_planner.turnaround_bound import smallest_entry_radius
        found = smallest_entry_radius(tolerance=PITCH_TOLERANCE, geometry=geometry)
        shortest = (found.upper, curve_entering(found.upper).total_length)
    ga_total = paper_values.claim('ga_total_m').value
    entry = brentq(lambda r: curve_entering(r).total_length - ga_total, 3.0, radius,
                   xtol=1e-12)
    return PaperComparison(
        contact=tuple(contact),
        grid_all=paper_methods.first_grid_contact(1.0, 'all_pairs', geometry=geometry),
        grid_nearest=paper_methods.first_grid_contact(1.0, 'nearest_centre',
                                                      geometry=geometry),
        at_checked_moment=_least_at(paper_values.claim('checked_moment_s').value, geometry),
        pitch=float(pitch), end_only=end_only, pitch_grid=pitch_grid, grid_pitch=grid_pitch,
        golden=golden, golden_bracket=golden_bracket, claimed_pitch_margin=margin,
        claimed_pitch_contact_radius=radius_hit, curve=curve,
        shortest=shortest, entry_for_ga_total=float(entry),
        speed=speed_deviation(geometry), table1=paper_tables_check.compare_table1(geometry),
        table2=paper_tables_check.compare_table2(geometry),
        seconds=time.monotonic() - started)
