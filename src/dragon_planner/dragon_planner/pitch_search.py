"""
Minimal spiral pitch: the head coils in to the turnaround circle without any bench contact.

A pitch is feasible when no two non-adjacent benches touch at any moment of its coil-in until
the head reaches the turnaround circle (``pitch_margin``: ``pitch_feasibility`` decides it,
``pitch_margin`` measures it as a certified least clearance, ``final_clearance`` looks only at
the last moment).  ``search_pitch`` finds the least feasible pitch of a bracket: by a root
finder on the margin (``method='illinois'``) or by the yes/no threshold searches.

The searches of ``line_search`` assume the predicate is monotone (infeasible below the answer,
feasible above).  For the base case the whole default bracket [0.30, 0.55] m is monotone
(test_pitch_search.py checks ``pitch_feasibility`` on a grid over it): below ~0.40 m the chain
already collides at t = 0 (ring spacing p against bench width 0.30 m plus the corners sticking
out), in between the first contact comes later and later, and above the answer no contact
happens before the circle.
"""

from dataclasses import dataclass
import math

from dragon_collision.contact_search import COARSE_TRAVEL, CONTACT_PLACEMENTS, earliest_contact
from dragon_collision.contact_search import SEARCH_BYTES
from dragon_kinematics import contest
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.request_budget import Estimate
from dragon_kinematics.scenarios import coil_in

from .line_search import METHODS as LINE_METHODS, RESPHI, SearchResult, threshold_search
from .pitch_margin import coil_in_duration, final_clearance, pitch_feasibility, pitch_margin
from .pitch_margin import PitchFeasibility, TAIL_WINDOW, THETA0
from .root_search import illinois

__all__ = ['DEFAULT_BRACKET', 'search_pitch', 'search_pitch_estimate']

DEFAULT_BRACKET = (0.30, contest.COIL_IN_PITCH_M)
CHECKS = ('whole_path', 'end_only')
#: Seconds before an overlap's deepest point searched for its first contact.
FIRST_CONTACT_WINDOW = 0.5
#: Search methods: the margin root finder (default) and the yes/no threshold searches.
METHODS = ('illinois',) + LINE_METHODS


@dataclass(frozen=True)
class PitchSearchResult:
    """
    Minimal pitch (m) and how the search got there.

    pitch: 'illinois': the upper end of the final bracket [lower, upper] (certified feasible),
    the threshold searches: its midpoint (upper - lower <= tolerance; lower is infeasible,
    upper feasible); method; iterations, evaluations (coil-ins checked); lower_history /
    upper_history: the bracket after each iteration (from the initial one); check:
    'whole_path' or 'end_only'; limiting: PitchFeasibility at ``lower`` (the contact that
    stops a slightly smaller pitch; for 'illinois' the first contact within
    FIRST_CONTACT_WINDOW s before the least clearance) or None when lower was never evaluated.

    Bisection halves the bracket each time: from 0.1 m to 1e-3 m in ceil(log2 100) = 7 steps.
    The end-only check puts the threshold at 0.4202 m, 0.03 m below the whole-path one
    (test_pitch_search.py measures the gap):

    >>> r = search_pitch(0.40, 0.50, tolerance=1e-3, method='bisection', check='end_only')
    >>> r.iterations, len(r.upper_history), r.upper - r.lower <= 1e-3, r.lower < 0.4202 < r.upper
    (7, 8, True, True)
    """

    pitch: float
    lower: float
    upper: float
    method: str
    iterations: int
    evaluations: int
    lower_history: tuple
    upper_history: tuple
    check: str
    limiting: object


def search_pitch(pitch_min: float = DEFAULT_BRACKET[0], pitch_max: float = DEFAULT_BRACKET[1],
                 tolerance: float = 1e-6, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                 method: str = 'illinois', geometry: BenchGeometry = BenchGeometry(),
                 check: str = 'whole_path', check_bracket: bool = False,
                 theta0: float = THETA0) -> PitchSearchResult:
    """
    Smallest contact-free pitch (m) in [pitch_min, pitch_max], to ``tolerance`` (m).

    Contact-free: no two non-adjacent benches touch while the head coils in from theta = 32 pi
    to the turnaround circle (``check='whole_path'``).

    Parameters
    ----------
    pitch_min, pitch_max : float
        The bracket (m); it must be monotone (see the module docstring).
    tolerance : float
        Width (m) of the final bracket.
    turnaround_radius : float
        Radius (m) of the circle the head must reach without contact.
    method : str
        'illinois' (root finder on the signed margin ``pitch_margin``, about 6 certified
        evaluations; answers the certified-feasible upper end of the final bracket), or the
        yes/no threshold searches 'improved_golden' (the paper's), 'golden', 'bisection'
        (answer the bracket's midpoint).
    geometry : BenchGeometry
        The benches.
    theta0 : float
        Polar angle (rad) of the head front handle at t = 0 (32 pi: ring 16).
    check : str
        'whole_path' (the contest question) or 'end_only' (only the moment the head reaches
        the circle, for comparison).
    check_bracket : bool
        Verify the bracket's ends first (the root finder always evaluates them).

    Returns
    -------
    PitchSearchResult
        The pitch, the final bracket, its history and the evaluations it took.

    Raises
    ------
    ValueError
        Non-finite, non-positive or inverted bounds, a non-positive tolerance, an unknown
        method or check, ends that do not bracket.

    Examples
    --------
    >>> r = search_pitch(0.40, 0.50, tolerance=1e-3)
    >>> r.method, r.lower < 0.4503374 <= r.upper, r.upper - r.lower <= 1e-3
    ('illinois', True, True)

    """
    pitch_min = positive('pitch_min', pitch_min)
    pitch_max = positive('pitch_max', pitch_max)
    positive('tolerance', tolerance)
    turnaround_radius = positive('turnaround_radius', turnaround_radius)
    if check not in CHECKS:
        raise ValueError(f'unknown check {check!r}; expected one of {CHECKS}')
    if method not in METHODS:
        raise ValueError(f'unknown method {method!r}; expected one of {METHODS}')
    if method == 'illinois':
        return _root_search(pitch_min, pitch_max, tolerance, turnaround_radius, geometry, check,
                            theta0)
    return _threshold_search(pitch_min, pitch_max, tolerance, turnaround_radius, geometry,
                             check, theta0, method, check_bracket)


def _threshold_search(pitch_min, pitch_max, tolerance, turnaround_radius, geometry, check,
                      theta0, method, check_bracket):
    """
    ``search_pitch`` by a yes/no threshold search of ``line_search`` (``method``).

    Each evaluation is a whole ``pitch_feasibility`` (or, for 'end_only', the clearance at
    the circle); the contact of the final infeasible end is the limiting one.
    """
    seen = {}

    def feasible(p):
        if check == 'end_only':
            return final_clearance(p, turnaround_radius, geometry, theta0) > 0.0
        seen[p] = pitch_feasibility(p, turnaround_radius, geometry, earliest=False,
                                    theta0=theta0)
        return seen[p].feasible

    result: SearchResult = threshold_search(feasible, pitch_min, pitch_max, tolerance,
                                            method=method, check_bracket=check_bracket)
    return _search_result(result, check, seen.get(result.lower))


def _search_result(result, check, limiting):
    """Return the PitchSearchResult of a line or root search's SearchResult."""
    return PitchSearchResult(pitch=result.answer, lower=result.lower, upper=result.upper,
                             method=result.method, iterations=result.iterations,
                             evaluations=result.evaluations,
                             lower_history=result.lower_history,
                             upper_history=result.upper_history, check=check,
                             limiting=limiting)


def _root_search(pitch_min, pitch_max, tolerance, turnaround_radius, geometry, check, theta0):
    """
    ``search_pitch(method='illinois')``: the margin's sign change, certified both sides.

    The margins steer the root finder and come with their signs proven (``pitch_margin``);
    only a margin the branch and bound could not prove (a clearance grazing zero) is handed
    to the yes/no ``pitch_feasibility``.
    """
    seen = {}

    def margin(p):
        if check == 'end_only':
            return final_clearance(p, turnaround_radius, geometry, theta0)   # exact: one frame
        seen[p] = pitch_margin(p, turnaround_radius, geometry, theta0=theta0)
        return seen[p].value

    def confirm(p):
        known = seen.get(p)
        if known is None or known.certain:
            return None
        if pitch_feasibility(p, turnaround_radius, geometry, earliest=False,
                             theta0=theta0).feasible:
            return known.value
        return 0.5 * known.lower_bound   # a contact the bound's slack hid: the truth is here

    result = illinois(margin, pitch_min, pitch_max, tolerance, confirm=confirm)
    low = seen.get(result.lower)
    return _search_result(result, check,
                          None if low is None else _first_contact(low, geometry, theta0))


def _first_contact(margin, geometry, theta0):
    """Return the PitchFeasibility of an infeasible PitchMargin: its overlap's first contact."""
    scenario = coil_in(pitch=margin.pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    start = max(0.0, margin.time - FIRST_CONTACT_WINDOW)
    # A least clearance at t = 0 (always so when the head starts inside the circle: nothing to
    # coil in) has no window before it: the contact is there from the start.
    event = earliest_contact(scenario, start, margin.time) if margin.time > start else None
    if event is None:
        return PitchFeasibility(margin.pitch, False, margin.duration, margin.time,
                                margin.bench_a, margin.bench_b)
    return PitchFeasibility(margin.pitch, False, margin.duration, float(event.time),
                            int(event.bench_a), int(event.bench_b))


def _evaluations(method, width, tolerance):
    """Count the evaluations a pitch search needs to shrink ``width`` to ``tolerance`` (m)."""
    ratio = max(width / tolerance, 1.0)
    if method == 'bisection':
        return math.ceil(math.log2(ratio))
    if method == 'golden':
        return math.ceil(math.log(ratio) / -math.log(1.0 - RESPHI)) + 1
    if method == 'improved_golden':
        return math.ceil(math.log(ratio) / -math.log(RESPHI))
    # Illinois: both ends, then superlinear steps (order ~1.44): 10 for the default request,
    # which takes 6 (an allowance, not a forecast).
    return 2 + math.ceil(math.log(math.log(ratio) + 1.0) / math.log(1.442))


def search_pitch_estimate(request):
    """
    Estimate what ``search_pitch`` costs for ``request``, before it runs.

    The evaluations the method needs for the bracket and tolerance (bisection and the golden
    sections: their exact counts; the Illinois root finder: its typical count), each at least
    the coarse pass of the coil-in at ``pitch_min`` (the shortest in the bracket; the
    threshold searches look at its last ``TAIL_WINDOW`` s first), at
    ``dragon_collision.contact_search.CONTACT_PLACEMENTS`` per handle and frame; memory
    ``SEARCH_BYTES``.

    >>> from types import SimpleNamespace
    >>> default = SimpleNamespace(pitch_min=0.30, pitch_max=0.55, tolerance=1e-6,
    ...                           turnaround_radius=4.5, method='illinois',
    ...                           geometry=BenchGeometry(), theta0=THETA0)
    >>> search_pitch_estimate(default).what  # 2 + ceil(ln(ln(0.25 / 1e-6) + 1) / ln 1.442)
    '10 evaluations, each a contact search over at least 29.22 s of coil-in x 224 handles'

    Parameters
    ----------
    request : planner_requests.SearchPitchRequest
        The checked request (any object with its fields).

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Its work in placements, its peak memory, and how to ask for less.

    """
    n = _evaluations(request.method, request.pitch_max - request.pitch_min, request.tolerance)
    duration = coil_in_duration(request.pitch_min, request.turnaround_radius, request.theta0)
    if request.method != 'illinois':
        duration = min(duration, TAIL_WINDOW)
    frames = duration / COARSE_TRAVEL + 1.0     # head speed 1 m/s: seconds = metres
    h = request.geometry.n_handles
    return Estimate(n * frames * h * CONTACT_PLACEMENTS, SEARCH_BYTES,
                    '%d evaluations, each a contact search over at least %.4g s of coil-in x '
                    '%d handles' % (n, duration, h),
                    'raise tolerance or narrow [pitch_min, pitch_max]')
