"""
Minimal spiral pitch: the head coils in to the turnaround circle without any bench contact.

Feasibility of a pitch p (m): the coil-in scenario of that pitch (head front handle at
theta0 = 32 pi at t = 0, i.e. on ring 16 at r = 16 p, moving inward) has no contact between
two non-adjacent benches at ANY moment from t = 0 until the head front handle reaches the
turnaround circle r = R, at t = T(p) = L(32 pi) - L(R / b) (head speed 1 m/s; the geometry
does not depend on the speed).  ``dragon_collision.contact_search.earliest_contact`` decides
that with a certified step bound, so a brief contact between samples cannot be missed.

Checking only the last moment (``final_clearance``) is not enough: the head bench passes the
benches of the next ring out one after the other, and the clearance dips at each pass, so the
last dip before the circle is deeper than the clearance at the circle itself.  The end-only
threshold is about 0.03 m lower than the true one (``search_pitch(..., check='end_only')``;
the tests measure the gap).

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
from dragon_collision.contact_search import min_clearance_over, SEARCH_BYTES
from dragon_collision.frame_check import check_frame
from dragon_kinematics import contest, spiral
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.request_budget import Estimate
from dragon_kinematics.scenarios import coil_in
import numpy as np

from .line_search import METHODS as LINE_METHODS, RESPHI, SearchResult, threshold_search
from .root_search import illinois

__all__ = ['coil_in_duration', 'DEFAULT_BRACKET', 'final_clearance', 'pitch_feasibility',
           'pitch_margin', 'search_pitch', 'search_pitch_estimate']

DEFAULT_BRACKET = (0.30, contest.COIL_IN_PITCH_M)
THETA0 = contest.COIL_IN_THETA0_RAD
CHECKS = ('whole_path', 'end_only')
#: Seconds before the circle checked first by the searches (contacts near the threshold).
TAIL_WINDOW = 30.0
#: Branch-and-bound tolerance (m) of ``pitch_margin``: a looser bound is cheaper, and only
#: margins closer to zero than this need the yes/no contact check to certify their sign.
MARGIN_TOL = 1e-3
#: Seconds before an overlap's deepest point searched for its first contact.
FIRST_CONTACT_WINDOW = 0.5
#: Search methods: the margin root finder (default) and the yes/no threshold searches.
METHODS = ('illinois',) + LINE_METHODS


def coil_in_duration(pitch: float,
                     turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                     theta0: float = THETA0) -> float:
    """
    Time (s at 1 m/s) for the head front handle to go from ``theta0`` (32 pi) to r = R.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        R (m).
    theta0 : float
        The head front handle's polar angle (rad) at t = 0.

    Returns
    -------
    float
        The spiral's arc length (m) from theta0 in to r = R, so the seconds at 1 m/s; zero
        when the head already starts inside the circle (theta0 / 2 pi * pitch <= R).

    """
    pitch = positive('pitch', pitch)
    radius = positive('turnaround_radius', turnaround_radius)
    b = spiral.spiral_b(pitch)
    theta_end = radius / b
    if theta_end >= theta0:
        return 0.0
    return float(spiral.arc_length(theta0, b) - spiral.arc_length(theta_end, b))


@dataclass(frozen=True)
class PitchFeasibility:
    """
    Whether a pitch (m) coils in to the circle contact-free.

    duration: s (head speed 1 m/s) from t = 0 to the circle; contact_time: s of the first
    contact (None when feasible), between benches bench_a < bench_b (-1 when feasible).
    """

    pitch: float
    feasible: bool
    duration: float
    contact_time: object
    bench_a: int
    bench_b: int


def pitch_feasibility(pitch: float, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                      geometry: BenchGeometry = BenchGeometry(),
                      earliest: bool = True, theta0: float = THETA0) -> PitchFeasibility:
    """
    Decide feasibility over the whole coil-in to the circle (see the module docstring).

    The contest's 0.55 m coils in to the 4.5 m circle without contact (the least pitch that
    does is 0.4503 m, test_pitch_search.py), the head travelling the spiral's arc length
    L(32 pi) - L(4.5 / b) to get there; at 0.40 m the benches touch from t = 0 on:

    >>> import math
    >>> free = pitch_feasibility(0.55)
    >>> free.feasible, free.contact_time
    (True, None)
    >>> def arc_length(theta, b=0.55 / (2.0 * math.pi)):
    ...     return b / 2.0 * (theta * math.hypot(1.0, theta) + math.asinh(theta))
    >>> abs(free.duration - (arc_length(32.0 * math.pi) - arc_length(9.0 * math.pi / 0.55))) < 1e-9
    True
    >>> tight = pitch_feasibility(0.40)
    >>> tight.feasible, tight.contact_time
    (False, 0.0)

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius (m) of the circle the head coils in to.
    geometry : BenchGeometry
        The benches.
    earliest : bool
        Scan from t = 0 and report the earliest contact. False (what the searches use) checks
        the last ``TAIL_WINDOW`` seconds first, where the contacts of pitches near the
        threshold are, and the rest only if that part is clear: the same verdict, sooner for
        infeasible pitches, but the contact reported is the earliest of the part it was in.
    theta0 : float
        The head front handle's polar angle (rad) at t = 0.

    Returns
    -------
    PitchFeasibility
        feasible; duration (s at 1 m/s) to the circle; contact_time (s, None when feasible)
        between benches bench_a < bench_b (-1 when feasible).

    """
    duration = coil_in_duration(pitch, turnaround_radius, theta0)
    scenario = coil_in(pitch=pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    if duration > 0.0:
        split = 0.0 if earliest else max(0.0, duration - TAIL_WINDOW)
        windows = [(split, duration)] + ([(0.0, split)] if split > 0.0 else [])
        for start, end in windows:
            event = earliest_contact(scenario, start, end)
            if event is not None:
                return PitchFeasibility(float(pitch), False, duration, float(event.time),
                                        int(event.bench_a), int(event.bench_b))
        return PitchFeasibility(float(pitch), True, duration, None, -1, -1)
    check = check_frame(scenario.state(np.array([0.0])).positions[:, 0], geometry)
    if check.in_contact:
        a, b = check.min_pair
        return PitchFeasibility(float(pitch), False, 0.0, 0.0, int(a), int(b))
    return PitchFeasibility(float(pitch), True, 0.0, None, -1, -1)


def final_clearance(pitch: float, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                    geometry: BenchGeometry = BenchGeometry(), theta0: float = THETA0) -> float:
    """
    Least clearance (m) of non-adjacent benches at the moment the head reaches the circle.

    Parameters
    ----------
    pitch, turnaround_radius, geometry, theta0
        As in ``pitch_feasibility``.

    Returns
    -------
    float
        The clearance (m): <= 0 a contact.

    """
    duration = coil_in_duration(pitch, turnaround_radius, theta0)
    scenario = coil_in(pitch=pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    positions = scenario.state(np.array([duration])).positions[:, 0]
    return float(check_frame(positions, geometry).min_clearance)


@dataclass(frozen=True)
class PitchMargin:
    """
    Signed margin of a pitch (m): the least clearance (m) over the coil-in to the circle.

    value: the least clearance found at a sample (m; <= 0 is a real contact) and lower_bound
    (m) <= the true least clearance <= value; time (s) and bench_a < bench_b: where the least
    clearance was found; duration: s to the circle; sign_proven: the branch and bound proved
    the sign of the true least clearance (see ``certain``).
    """

    pitch: float
    value: float
    lower_bound: float
    time: float
    bench_a: int
    bench_b: int
    duration: float
    sign_proven: bool = False

    @property
    def certain(self) -> bool:
        """Whether the sign of ``value`` is the verdict (else ask ``pitch_feasibility``)."""
        return self.sign_proven or self.value <= 0.0 or self.lower_bound > 0.0


def pitch_margin(pitch: float, turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                 geometry: BenchGeometry = BenchGeometry(),
                 tol: float = MARGIN_TOL, theta0: float = THETA0) -> PitchMargin:
    """
    Least clearance (m) over the whole coil-in to the circle, bounded to ``tol`` (m).

    ``min_clearance_over`` (branch and bound with the certified step bound) gives a sample
    value v and a lower bound v - tol of the true least clearance, and goes on where the bound
    is <= 0 until the sign of a clearance closer to zero than ``tol`` is proven as well
    (``certain``: one pass instead of a margin and a yes/no check).  A continuous function of
    the pitch whose sign change is the minimal pitch (``search_pitch(method='illinois')``).

    Parameters
    ----------
    pitch, turnaround_radius, geometry, theta0
        As in ``pitch_feasibility``.
    tol : float
        Accuracy (m, > 0) of the least clearance.

    Returns
    -------
    PitchMargin
        value (m, <= 0 a contact), lower_bound <= the true least clearance <= value, where
        (time s, bench_a < bench_b), duration (s) and whether the sign is ``certain``.

    """
    pitch = positive('pitch', pitch)
    duration = coil_in_duration(pitch, turnaround_radius, theta0)
    scenario = coil_in(pitch=pitch, head_speed=1.0, geometry=geometry, theta0=theta0)
    if duration == 0.0:
        check = check_frame(scenario.state(np.array([0.0])).positions[:, 0], geometry)
        a, b = check.min_pair
        value = float(check.min_clearance)
        return PitchMargin(pitch, value, value, 0.0, int(a), int(b), 0.0)
    least = min_clearance_over(scenario, 0.0, duration, tol=tol, certify_sign=True)
    return PitchMargin(pitch, float(least.value), float(least.lower_bound), float(least.time),
                       int(least.bench_a), int(least.bench_b), duration, least.sign_proven)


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
