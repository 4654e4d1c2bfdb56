"""
The first contact on a user's route: the head runs along it at a constant speed, or none.

``first_contact_on_route`` proves first that the chain follows the route with every handle
moving forward, continuously (``dragon_kinematics.followability.check_followable``), then runs
the certified earliest-contact search of ``contact_search`` over the route's whole time, its
steps cleared by how far the handles travel along the route rather than by rates (that
module's docstring): a contact however brief is not skipped. ``first_contact_estimate`` prices
that work before it runs (``dragon_kinematics.request_budget``).
"""

from dragon_kinematics.followability import check_followable
from dragon_kinematics.request_budget import Estimate
from dragon_kinematics.route_request import followability_estimate

from .contact_search import COARSE_TRAVEL, CONTACT_PLACEMENTS, earliest_contact, SEARCH_BYTES

__all__ = ['first_contact_estimate', 'first_contact_on_route', 'route_search_estimate']


def first_contact_on_route(scenario, time_tol=1e-9, use_repeats=True, check=True):
    """
    Earliest contact of two non-adjacent benches while the head runs along a route, or None.

    The window is ``scenario.t_default``: from the route's first point to its last. The same
    search as the coil-in limit (``contact_search``), but its steps are cleared by how far the
    handles travel along the route, not by rates (``_step_bound.route_lower_bound``: a bench
    crossing a corner between two samples turns while its sampled rates are those of straight
    motion): no assumption on the motion but that every handle moves forward, continuously,
    which ``dragon_kinematics.followability.check_followable`` proves first (``check``; it holds
    while no link's stretch of path turns by more than a right angle). The repeat reduction
    holds on any route the chain follows continuously (``dragon_kinematics.repeats``).

    Parameters
    ----------
    scenario : dragon_kinematics.scenarios.Scenario
        From ``dragon_kinematics.scenarios.route_scenario``.
    time_tol : float
        Accuracy (s) of the contact time.
    use_repeats : bool
        Follow only benches 0 and 1 past ``repeat_time`` (the same answer; False: every pair).
    check : bool
        Prove the handles' forward motion first (False: the caller has).

    Returns
    -------
    ContactEvent or None
        time (s from the route's start), bench_a < bench_b; None: no contact on the way.

    Raises
    ------
    ChainError
        A turn the chain cannot follow, or a link spanning more than a right angle of turning
        (its handles may move backwards): 'at t = X s handle k: ...'.
    ValueError
        A bad tolerance, fewer than three benches.

    Examples
    --------
    30 benches along +x, round a circle of 4.3 m and straight down across their own body: the
    head bench meets bench 16 (checked against shapely polygons in test_route_contact.py):

    >>> import math
    >>> from dragon_kinematics.bench import BenchGeometry
    >>> from dragon_kinematics.route import ArcSpec, LineSpec, Route
    >>> from dragon_kinematics.scenarios import route_scenario
    >>> loop = Route.from_pieces([LineSpec((0, 0), (10, 0)),
    ...                           ArcSpec((10, 4.3), 4.3, -math.pi / 2, 1.5 * math.pi),
    ...                           LineSpec((5.7, 4.3), (5.7, -10))])
    >>> event = first_contact_on_route(route_scenario(loop, 1.0, BenchGeometry(n_benches=30)))
    >>> round(event.time, 3), event.bench_a, event.bench_b
    (34.138, 0, 16)

    """
    links = scenario.geometry.link_lengths()
    if check:
        check_followable(scenario.route, links, scenario.head_speed).require_monotone()
    t_start, t_end = scenario.t_default
    return earliest_contact(scenario, t_start, t_end, time_tol=time_tol, use_repeats=use_repeats)


def first_contact_estimate(request):
    """
    Estimate what ``first_contact_on_route`` costs on the request's route, before it runs.

    The followability proof (``dragon_kinematics.route_request.followability_estimate``) and
    the contact search's coarse frames over the route at ``CONTACT_PLACEMENTS`` per handle
    and frame; memory ``SEARCH_BYTES``.

    >>> from types import SimpleNamespace
    >>> from dragon_kinematics.bench import BenchGeometry
    >>> from dragon_kinematics.route import Route
    >>> line = Route.from_points([(0.0, 0.0), (1000.0, 0.0)])
    >>> first_contact_estimate(SimpleNamespace(route=line, geometry=BenchGeometry())).what
    'a 1000 m path: its followability and a contact search (501 coarse frames x 224 handles)'

    Parameters
    ----------
    request : dragon_planner.planner_requests.FirstContactRequest
        The checked request (any object with its ``route`` and ``geometry``).

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Its work in placements, its peak memory, and how to ask for less.

    """
    frames = request.route.length / COARSE_TRAVEL + 1.0
    search = 'a contact search (%d coarse frames x {handles} handles)' % frames
    return route_search_estimate(request, frames, CONTACT_PLACEMENTS, search)


def route_search_estimate(request, frames, per_frame, search):
    """
    Estimate a search over the request's route: its followability proof, then the search.

    The proof as ``dragon_kinematics.route_request.followability_estimate`` prices it; the
    search in memory ``SEARCH_BYTES``. Used by ``first_contact_estimate`` and the planner's
    ``path_head_speed_estimate``.

    Parameters
    ----------
    request
        Any object with a ``route`` (``dragon_kinematics.route.Route``) and a ``geometry``.
    frames, per_frame : float
        The search's frames, and its placements per handle and frame.
    search : str
        The search in words, ``{handles}`` standing for the number of handles.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Placements of proof and search, the search's memory, the proof's hint.

    """
    route, h = request.route, request.geometry.n_handles
    proof = followability_estimate(route, request.geometry)
    return Estimate(proof.placements + frames * h * per_frame, SEARCH_BYTES,
                    'a %.6g m path: its followability and %s'
                    % (route.length, search.format(handles=h)), proof.hint)
