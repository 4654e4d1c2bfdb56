"""
What each planner request will cost, from its checked arguments, before it runs (no rclpy here).

Each function takes the checked request ``planner_requests`` made of a request and returns a
``dragon_kinematics.request_budget.Estimate``: its work in handle placements (one handle placed
at one time, the unit the node's measured throughput converts to seconds) and its peak memory
in bytes.  ``request_budget.check`` compares it with the node's budget (``request_timeout_s``
at the throughput measured at start, ``request_memory_mb``) and refuses it with the reason.

What is counted (cost ratios measured on this code, in placements, and bytes):

* ``max_head_speed``: the candidate grid, exactly: ceil(speed_limit (t_end - t_start) / 0.5 m)
  + 1 head positions x every handle, plus the refinement's allowance (``REFINE_FRAMES``
  frames of the whole chain); memory: one chunk of the grid being placed
  (``head_speed.GRID_CHUNK`` times x handles x ``PLACEMENT_BYTES``) and 16 B per grid time.
* ``coil_in_limit``: the coarse pass of the contact search over the whole coil-in (head travel
  to the spiral centre, every ``COARSE_TRAVEL`` m, every handle) at ``CONTACT_PLACEMENTS`` per
  handle and frame (measured 2.6-6.9); memory ``SEARCH_BYTES``.
* ``search_pitch``: the evaluations the method needs for the bracket and tolerance (bisection
  and the golden sections: their exact counts; the Illinois root finder: its typical count),
  each at least the coarse pass of the coil-in at ``pitch_min`` (the shortest in the bracket;
  the threshold searches look at its last ``TAIL_WINDOW`` s first); memory ``SEARCH_BYTES``.
* ``first_contact`` and ``path_head_speed`` on a path of the client's own: the followability
  proof (``dragon_kinematics.route_request.followability_estimate``: a placement of every handle
  per quarter of the shortest link of head travel, twice) and, for the contact search,
  ``CONTACT_PLACEMENTS`` per handle and coarse frame over the path; for the head speed, its
  grid (at most ``head_speed.MAX_GRID`` positions); memory ``SEARCH_BYTES``.
* ``plan_turnaround`` (service and action): the GA answers its best design so far when its
  share of the time bound is up, so what must fit is the least answer: the requested design's
  evaluation (``DESIGN_PLACEMENTS``) and its check over the whole motion
  (``VERIFY_PLACEMENTS_PER_S`` per second of the motion window); memory ``DESIGN_BYTES`` and
  ``CACHE_ENTRY_BYTES`` per design the time bound lets it evaluate.

The searches adapt their work to what they find (halving near a contact, the root finder's
steps): beyond these counts the time bound and the cooperative stop hold them.
"""

import math

from dragon_collision.contact_search import COARSE_TRAVEL
from dragon_kinematics import contest, spiral
from dragon_kinematics.request_budget import Estimate, PLACEMENT_BYTES
from dragon_kinematics.route_request import followability_estimate
from dragon_kinematics.turnaround_shape import TurnaroundShape

from .head_speed import GRID_CHUNK, GRID_STEP_M, MAX_GRID
from .line_search import RESPHI
from .pitch_search import coil_in_duration, TAIL_WINDOW
from .turnaround_design import design_length, FITNESS_WINDOW

__all__ = ['coil_in_limit_estimate', 'ga_reserve_s', 'max_head_speed_estimate',
           'route_estimate', 'search_pitch_estimate', 'turnaround_estimate']

#: Frames of the whole chain the fixed point's refinement places (ends, candidate peaks and
#: their Brent steps: ~100 seen, 200 allowed).
REFINE_FRAMES = 200
#: Placements per handle and coarse frame of a contact search (SAT, pair bounds, halving).
CONTACT_PLACEMENTS = 6.0
#: Working memory of one contact search (chunks of 9 frames; measured at most 4.4 MB).
SEARCH_BYTES = 32 * 2 ** 20
#: One design's fitness (continuity sampled every 0.05 s, clearance over the fitness
#: window), in placements: measured 0.04-0.6 s at 1.5e6 placements/s.
DESIGN_PLACEMENTS = 6e5
#: The whole-motion check, per second of its window (measured 1230-2150).
VERIFY_PLACEMENTS_PER_S = 2500.0
#: Working memory of one design evaluation (measured at most 28 MB) and of one cached result.
DESIGN_BYTES = 64 * 2 ** 20
CACHE_ENTRY_BYTES = 1024
#: The fewest placements a design evaluation took (for the count the time bound admits).
DESIGN_PLACEMENTS_MIN = 5e4
#: Seconds of the motion before the S-curve and after the tail left it (whole_motion_window).
VERIFY_MARGIN_S = -contest.TURNAROUND_WINDOW_S[0] + 10.0


def _handles(geometry):
    return geometry.n_benches + 1


def max_head_speed_estimate(request):
    """
    Estimate of ``max_head_speed`` for ``request``: its grid over the widest window (see above).

    Parameters
    ----------
    request : planner_requests.MaxHeadSpeedRequest
        The checked request.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate

    """
    travel = request.speed_limit * (request.t_end - request.t_start)
    n_times = max(int(math.ceil(travel / GRID_STEP_M)), 1) + 1
    h = _handles(request.geometry)
    return Estimate(
        (n_times + REFINE_FRAMES) * h,
        min(n_times, GRID_CHUNK) * h * PLACEMENT_BYTES + 16.0 * n_times,
        'a grid of %d head positions (%.4g m of head travel at 0.5 m) x %d handles'
        % (n_times, travel, h),
        'lower speed_limit or narrow the window [t_start, t_end] (the grid spans speed_limit '
        'x (t_end - t_start) of head travel)')


def coil_in_limit_estimate(request):
    """
    Estimate of ``coil_in_limit`` for ``request``: the coarse pass to the spiral centre.

    Parameters
    ----------
    request : planner_requests.CoilInLimitRequest
        The checked request.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate

    """
    travel = float(spiral.arc_length(request.theta0, spiral.spiral_b(request.pitch)))
    frames = travel / COARSE_TRAVEL + 1.0
    h = _handles(request.geometry)
    return Estimate(frames * h * CONTACT_PLACEMENTS, SEARCH_BYTES,
                    'a contact search over %.4g m of coil-in (%d coarse frames x %d handles)'
                    % (travel, frames, h),
                    'lower pitch (the coil-in from ring 16 is 804 m per metre of pitch)')


def route_estimate(route, geometry, service):
    """
    Estimate of ``first_contact`` or ``path_head_speed`` (``service``) on ``route`` (see above).

    >>> from dragon_kinematics.bench import BenchGeometry
    >>> from dragon_kinematics.route import Route
    >>> line = Route.from_points([(0.0, 0.0), (1000.0, 0.0)])
    >>> route_estimate(line, BenchGeometry(), 'first_contact').what
    'a 1000 m path: its followability and a contact search (501 coarse frames x 224 handles)'

    Parameters
    ----------
    route : dragon_kinematics.route.Route
        The request's path.
    geometry : BenchGeometry
        The benches.
    service : str
        'first_contact' or 'path_head_speed'.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate

    """
    proof = followability_estimate(route, geometry)
    h = _handles(geometry)
    if service == 'first_contact':
        frames = route.length / COARSE_TRAVEL + 1.0
        work, what = frames * h * CONTACT_PLACEMENTS, 'a contact search (%d coarse frames' % frames
    else:
        frames = float(MAX_GRID + REFINE_FRAMES)
        work, what = frames * h, 'a grid of at most %d head positions' % MAX_GRID
    return Estimate(proof.placements + work, SEARCH_BYTES,
                    'a %.6g m path: its followability and %s x %d handles)'
                    % (route.length, what, h), proof.hint)


def _evaluations(method, width, tolerance):
    """Count the evaluations a pitch search needs to shrink ``width`` to ``tolerance`` (m)."""
    ratio = max(width / tolerance, 1.0)
    if method == 'bisection':
        return math.ceil(math.log2(ratio))
    if method == 'golden':
        return math.ceil(math.log(ratio) / -math.log(1.0 - RESPHI)) + 1
    if method == 'improved_golden':
        return math.ceil(math.log(ratio) / -math.log(RESPHI))
    # Illinois: both ends, then superlinear steps (order ~1.44); 6 for the default request.
    return 2 + math.ceil(math.log(math.log(ratio) + 1.0) / math.log(1.442))


def search_pitch_estimate(request):
    """
    Estimate of ``search_pitch`` for ``request``: its evaluations, each at least one coil-in.

    Parameters
    ----------
    request : planner_requests.SearchPitchRequest
        The checked request.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate

    """
    n = _evaluations(request.method, request.pitch_max - request.pitch_min, request.tolerance)
    duration = coil_in_duration(request.pitch_min, request.turnaround_radius, request.theta0)
    if request.method != 'illinois':
        duration = min(duration, TAIL_WINDOW)
    frames = duration / COARSE_TRAVEL + 1.0     # head speed 1 m/s: seconds = metres
    h = _handles(request.geometry)
    return Estimate(n * frames * h * CONTACT_PLACEMENTS, SEARCH_BYTES,
                    '%d evaluations, each a contact search over at least %.4g s of coil-in x '
                    '%d handles' % (n, duration, h),
                    'raise tolerance or narrow [pitch_min, pitch_max]')


def _verify_placements(request):
    """Placements of the whole-motion check of the requested design (a TurnaroundRequest)."""
    shape = TurnaroundShape(request.turnaround_radius, request.radius_ratios,
                            request.sweep_weights)
    window = (VERIFY_MARGIN_S + float(request.geometry.link_lengths().sum())
              + design_length(request.pitch, shape))
    return max(window, FITNESS_WINDOW[1] - FITNESS_WINDOW[0]) * VERIFY_PLACEMENTS_PER_S


def turnaround_estimate(request, budget):
    """
    Estimate of ``plan_turnaround(request)``: its least answer (see above) and its memory.

    Parameters
    ----------
    request : planner_requests.TurnaroundRequest
        The checked request.
    budget : dragon_kinematics.request_budget.Budget
        Bounds how many designs the GA can evaluate, and so the memory its cache of results
        takes.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate

    """
    population, generations = request.config.population, request.config.generations
    designs = population + (generations - 1) * max(population - 2, 1)
    admitted = budget.seconds * budget.placements_per_s / DESIGN_PLACEMENTS_MIN
    kept = min(designs, admitted)
    return Estimate(DESIGN_PLACEMENTS + _verify_placements(request),
                    DESIGN_BYTES + CACHE_ENTRY_BYTES * kept,
                    'the requested design and its check over the whole motion (the GA answers '
                    'its best so far when its share of the time bound is up), up to %d designs '
                    'kept' % kept,
                    'raise request_timeout_s, or lower population and generations')


def ga_reserve_s(request, budget):
    """
    Seconds (s) to keep for the whole-motion check after the GA: twice its estimate.

    Parameters
    ----------
    request : planner_requests.TurnaroundRequest
        The checked request.
    budget : dragon_kinematics.request_budget.Budget
        Its throughput converts the estimate to seconds.

    Returns
    -------
    float

    """
    return 2.0 * budget.seconds_for(_verify_placements(request))
