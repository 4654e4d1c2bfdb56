"""
Contact search in time: the earliest contact and the least clearance of a moving dragon.

The quantity searched is the signed clearance c_ab(t) of every non-adjacent bench pair (see
``sat``): continuous in t, positive apart, zero touching, minus the depth overlapping.  The
earliest contact is the first t with min_ab c_ab(t) <= 0.

Why no earlier, shorter contact can be skipped.  At closest points p* of A and q* of B, with
unit normal n = (q* - p*) / c, the clearance changes at the relative speed of those points
along n: dc/dt = n . (v_B(q*) - v_A(p*)).  Writing v_B(q*) = v_B(p*) + omega_B J (q* - p*)
(B's rigid field carried to p*) and noting n . J n = 0,

    dc/dt = -n . w(p*),  w(x) = v_A(x) - v_B(x) (both rigid velocity fields),

and symmetrically dc/dt = -n . w(q*).  w is affine in x, so |w| is largest at a corner:
|dc/dt| <= min(delta_A, delta_B) with delta_A = max over A's corners of |w|; it is also below
the sum of the two benches' largest point speeds, |v_c| + |omega| R.  The depth of an overlap
obeys the same bound (its closest boundary points obey the same identity).  Velocities are
exact (handle velocities from the kinematics, omega = cross(link, dlink) / |link|^2).  With
alpha the bound over a step of length h and c0, c1 the sampled clearances at its ends,

    min c >= (c0 + c1 - alpha h) / 2,

and a step where that is positive holds no contact, however short.  Lower bounds of c0 and c1
serve as well (the bound grows with them): the searches sample the SAT gap, which is cheap,
has the sign of c and equals it when overlapping.  Steps that cannot be cleared this way are
halved (vectorised over all of them at once) until they clear, or until the clearance is
<= 0 at a sample, which brackets the sign change; a bracketed root finder
(``dragon_kinematics.roots``, not scipy.optimize: its import costs more than the search) then
refines the earliest bracket to ``time_tol``.  A near miss of a fraction of a millimetre only
makes the halving go deeper around it; it cannot hide a contact and cannot be taken for one.

Bounds over a step.  The rates are exact at the samples; between them we take the sup of a
rate r as KAPPA * max(r0, r1) + 2 |r1 - r0| + 1 mm/s (KAPPA = 2).  That is the one
modelling assumption: the motion is smooth on the step scale.  Coarse steps are 2 m of head
travel; on the contest motions sampled 100 times finer the clearance rates stay below 0.49
(coil-in) and 0.56 (turnaround, whose arc joints are the worst case) of their step bounds,
while the instantaneous bound min(delta_A, delta_B) is reached to 0.999 (the tests check
both).  On short steps (no point of the pair travels more than 1 cm) a second bound is
taken as well, the better one kept (``_step_bound.axis_lower_bound``): each SAT axis gap g_k
(<= c) with its exact rate at both ends, under the same assumption on g_k'.  Near a closest
approach dc/dt passes through zero while the corner speed does not, so the first bound needs
steps of the size of the clearance and this one of its square root: proving a clearance of
7e-8 m positive takes a few hundred pair-steps instead of ~48,000 (the tests measure the fine
rates against it on the contest's closest passes: at most 0.50 of the bound).  Pairs are
restricted with the same kind of bound: over a step a bench stays
within a circle about the midpoint of its centre's chord (``_swept_pairs``), so pairs whose
circles are apart cannot meet in that step and are cleared without being looked at (one k-d
tree for a whole batch of steps).

On a route of your own (``route_contact.first_contact_on_route``) rates are no guide between
samples: a bench whose handles cross a corner turns by the corner's angle between two samples
at which it moves straight.  There every bound of a step (pair clearance, swept circles,
circle gaps) comes from how far the handles travel along the route instead
(``_step_bound.route_lower_bound``), which needs nothing but handles moving forward,
continuously; the route's followability certificate proves that first.

Later configurations repeat earlier ones (``dragon_kinematics.repeats``): past
``repeat_time`` (about one link of travel into the window) every configuration of a pair
behind bench 1 already occurred, no later, either before that moment or in a pair of bench 0
or bench 1.  The searches therefore check all pairs up to ``repeat_time`` and only the pairs
of benches 0 and 1 after it: the same earliest contact and the same least clearance, at a
small fraction of the pairs.
"""

from dataclasses import dataclass, field
import functools
import math

from dragon_kinematics import contest, spiral
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError
from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.request_budget import Estimate
from dragon_kinematics.roots import bracketed_root
from dragon_kinematics.scenarios import coil_in
import numpy as np

from ._least_clearance import min_clearance_over, MinClearance
from ._search_grid import check_window, COARSE_TRAVEL, MIN_WIDTH, pair_clearance, phase_chunks
from ._search_grid import split_steps
from ._step_bound import step_lower_bound, Steps
from ._swept_pairs import coarse_steps
from .broad_phase import candidate_pairs
from .sat import signed_clearance

__all__ = ['COARSE_TRAVEL', 'coil_in_limit', 'coil_in_limit_estimate', 'CONTACT_PLACEMENTS',
           'earliest_contact', 'min_clearance_over', 'MinClearance', 'NoContact', 'SEARCH_BYTES']

# Brackets are narrowed by halving to this width (s) before the root finder takes over.
_BRACKET_WIDTH = 1e-3
#: What a contact search costs, for the request budgets (``dragon_kinematics.request_budget``):
#: placements per handle and coarse frame (SAT, pair bounds, halving: 2.6-6.9 measured on the
#: contest's motions) and one search's working memory (chunks of 9 frames: at most 4.4 MB).
CONTACT_PLACEMENTS = 6.0
SEARCH_BYTES = 32 * 2 ** 20


@dataclass(frozen=True)
class ContactEvent:
    """
    First contact found by ``earliest_contact``.

    time: s, to ``time_tol``; bench_a < bench_b: the pair; clearance_rate: d c / d t there
    (m/s, < 0 for a crossing contact; 0 when it started at t_start or grazes); grazing: the
    clearance only touched 0 without a sign change resolvable at 1e-9 s.  ``state`` is the
    ChainState at ``time`` (computed on first access).

    The contest's first contact (412.473838 s, checked against a 40-digit mpmath root in
    test_coil_in_limit.py) is a crossing one: the clearance falls through zero.

    >>> from dragon_kinematics.scenarios import coil_in
    >>> event = earliest_contact(coil_in(), 412.0, 413.0)
    >>> round(event.time, 6), event.clearance_rate < 0.0, event.grazing
    (412.473838, True, False)
    >>> event.state.positions.shape             # the whole chain at that moment
    (224, 1, 2)
    """

    time: float
    bench_a: int
    bench_b: int
    clearance_rate: float
    grazing: bool
    scenario: object = field(repr=False, compare=False)
    frames_evaluated: int = 0

    @functools.cached_property
    def state(self):
        """Return the ChainState of the whole chain at ``time``."""
        return self.scenario.state(np.array([self.time]))


def earliest_contact(scenario, t_start, t_end, time_tol=1e-9, use_repeats=True):
    """
    Earliest time in [t_start, t_end] (s) at which two non-adjacent benches touch or overlap.

    The search cannot skip a contact, however brief (module docstring).

    Parameters
    ----------
    scenario : dragon_kinematics.scenarios.Scenario
        Any motion (coil-in, turnaround...).
    t_start, t_end : float
        The window (s), t_start < t_end.
    time_tol : float
        Accuracy (s) of the contact time.
    use_repeats : bool
        Follow only benches 0 and 1 past ``repeat_time`` (the same answer); False checks
        every pair over the whole window (the reference the tests compare with).

    Returns
    -------
    ContactEvent or None
        The first contact (a contact already present at t_start is reported at t_start), or
        None when the window is contact-free.

    Raises
    ------
    ValueError
        A bad window or tolerance, fewer than three benches.
    ChainError
        The chain cannot be placed somewhere in the window before any contact.

    Examples
    --------
    The coil-in limit of the contest (412.473838 s, the head bench and bench 8; checked
    against a 40-digit mpmath root in test_coil_in_limit.py):

    >>> from dragon_kinematics.scenarios import coil_in
    >>> event = earliest_contact(coil_in(), 400.0, 420.0)
    >>> round(event.time, 6), event.bench_a, event.bench_b
    (412.473838, 0, 8)

    """
    t_start, t_end = check_window(scenario, t_start, t_end)
    time_tol = positive('time_tol', time_tol)
    evaluated = 0
    first = True
    for frames, rows in phase_chunks(scenario, t_start, t_end, use_repeats):
        evaluated += len(frames.times)
        if first:
            first = False
            event = _initial_contact(scenario, frames, evaluated)
            if event is not None:
                return event
        found = _resolve(scenario, coarse_steps(frames, rows=rows), time_tol)
        if found is not None:
            time, a, b, rate, grazing, extra = found
            return ContactEvent(time, a, b, rate, grazing, scenario, evaluated + extra)
    return None


def _initial_contact(scenario, frames, evaluated):
    """Return a ContactEvent at the first frame if two non-adjacent benches already meet."""
    first, second = candidate_pairs(frames.rects.center[0], frames.rects.radius[0], 0.0)
    if len(first) == 0:
        return None
    c = signed_clearance(frames.rects.take((0, first)), frames.rects.take((0, second)))
    if c.min() > 0.0:
        return None
    k = int(c.argmin())
    return ContactEvent(float(frames.times[0]), int(first[k]), int(second[k]), 0.0, False,
                        scenario, evaluated)


def _resolve(scenario, steps, time_tol):
    """
    Halve unresolved steps until each clears or a bracket is found; refine the earliest.

    Returns (time, a, b, rate, grazing, frames evaluated) or None.
    """
    evaluated = 0
    grazing = None
    upper = math.inf
    while steps is not None and len(steps.t0):
        checkpoint()
        bracket = (steps.v0.clearance > 0.0) & (steps.v1.clearance <= 0.0)
        if bracket.any():
            upper = min(upper, float(steps.t1[bracket].min()))
        width = steps.t1 - steps.t0
        stuck = ~bracket & (width <= MIN_WIDTH) & (steps.t0 < upper)
        if stuck.any():
            k = np.flatnonzero(stuck)[np.argmin(steps.t0[stuck])]
            grazing = (float(steps.t0[k]), int(steps.a[k]), int(steps.b[k]))
            upper = min(upper, grazing[0])
        # Only steps that may still hold the earliest contact matter; brackets while wide.
        live = (steps.t0 < upper) & ~stuck
        narrow = live & bracket & (width <= _BRACKET_WIDTH)
        todo = live & ~narrow
        if not todo.any():
            steps = steps.take(narrow)
            break
        halves, n, _ = split_steps(steps.take(todo), scenario)
        evaluated += n
        low = step_lower_bound(halves.v0, halves.v1, halves.t1 - halves.t0)
        steps = Steps.concat([halves.take(low <= 0.0), steps.take(narrow)])
    best = None
    if grazing is not None:
        best = (grazing[0], grazing[1], grazing[2], 0.0, True)
    if steps is not None:
        for k in np.argsort(steps.t0):
            if best is not None and steps.t0[k] >= best[0]:
                break
            checkpoint()
            a, b = int(steps.a[k]), int(steps.b[k])
            f = pair_clearance(scenario, a, b)
            lo, hi = float(steps.t0[k]), float(steps.t1[k])
            # The bracket's signs come from SAT gaps; the exact clearance has the same sign,
            # up to rounding right at a touch, where the end of the bracket is the answer.
            if f(hi) >= 0.0 or f(lo) <= 0.0:
                root = hi if f(lo) > 0.0 else lo
            else:
                root = bracketed_root(f, lo, hi, xtol=time_tol, rtol=4 * np.finfo(float).eps)
            if best is None or root < best[0]:
                h = 1e-6
                t_hi, t_lo = root + h, max(root - h, lo)
                rate = (f(t_hi) - f(t_lo)) / (t_hi - t_lo)
                best = (root, a, b, rate, False)
    if best is None:
        return None
    return best + (evaluated,)


@dataclass(frozen=True)
class CoilInLimitResult:
    """
    Coil-in limit: the first contact of two non-adjacent benches while coiling in.

    time: s (to 1e-6 s or better); bench_a < bench_b; clearance_rate: m/s at the contact;
    state: ChainState of the whole chain at ``time`` (computed on first access).

    The contest's problem 2 (412.473838 s, checked in test_coil_in_limit.py): the clearance
    falls through zero there, and ``state`` places the whole chain at that moment.

    >>> limit = coil_in_limit()
    >>> round(limit.time, 6), limit.clearance_rate < 0.0, limit.state.positions.shape
    (412.473838, True, (224, 1, 2))
    """

    time: float
    bench_a: int
    bench_b: int
    clearance_rate: float
    event: ContactEvent = field(repr=False)

    @property
    def state(self):
        """Return the ChainState of the whole chain at ``time``."""
        return self.event.state


class NoContact(ChainError):
    """
    No contact in the whole window: the head reached its end first (an answer, not a failure).

    Parameters
    ----------
    message : str
        What was searched, and until when.
    until_s : float
        When the head reaches the end of the window (s).

    """

    def __init__(self, message, until_s):
        super().__init__(message)
        self.until_s = until_s


def coil_in_limit(pitch=contest.COIL_IN_PITCH_M, head_speed=contest.HEAD_SPEED_M_S,
                  geometry=BenchGeometry(), theta0=contest.COIL_IN_THETA0_RAD):
    """
    Find the earliest contact of two non-adjacent benches on the coil-in of a spiral pitch.

    The window runs from t = 0 until the head reaches the spiral centre.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    head_speed : float
        Head speed (m/s).
    geometry : dragon_kinematics.bench.BenchGeometry
        The benches.
    theta0 : float
        The head front handle's polar angle (rad) at t = 0 (32 pi).

    Returns
    -------
    CoilInLimitResult
        time (s, to 1e-6 s or better), bench_a < bench_b, clearance_rate (m/s) and ``state``,
        the ChainState there.

    Raises
    ------
    ValueError
        Bad arguments.
    NoContact
        No two benches touch before the head reaches the spiral centre: an answer, certified
        like a contact (``until_s``: when the head gets there).
    ChainError
        The chain can no longer be placed before any contact (NoContact is one too).

    Examples
    --------
    The contest's problem 2: the head bench touches bench 8 at 412.473838 s (checked against
    a 40-digit mpmath root in test_coil_in_limit.py).

    >>> limit = coil_in_limit()
    >>> round(limit.time, 6), limit.bench_a, limit.bench_b
    (412.473838, 0, 8)

    """
    scenario = coil_in(pitch=pitch, head_speed=head_speed, geometry=geometry, theta0=theta0)
    t_end = (scenario.route.s_max - scenario.s_head0) / scenario.head_speed
    try:
        event = earliest_contact(scenario, 0.0, t_end, time_tol=1e-9)
    except ChainError as error:
        raise ChainError(f'no contact while the chain can be placed: {error}') from error
    if event is None:
        raise NoContact('no contact before the head reaches the spiral centre at t = %.6f s'
                        % t_end, t_end)
    return CoilInLimitResult(event.time, event.bench_a, event.bench_b, event.clearance_rate, event)


def coil_in_limit_estimate(request):
    """
    Estimate what ``coil_in_limit`` costs for ``request``, before it runs.

    Its coarse pass over the whole coil-in (head travel to the spiral centre, a frame every
    ``COARSE_TRAVEL`` m, every handle) at ``CONTACT_PLACEMENTS`` per handle and frame; memory
    ``SEARCH_BYTES``.  The search adapts its work to what it finds (halving near a contact):
    beyond this count the time bound and the cooperative stop hold it.

    >>> from types import SimpleNamespace
    >>> contest_coil = SimpleNamespace(pitch=0.55, geometry=BenchGeometry(),
    ...                                theta0=contest.COIL_IN_THETA0_RAD)
    >>> coil_in_limit_estimate(contest_coil).what      # 804.7 m per metre of pitch, 2 m frames
    'a contact search over 442.6 m of coil-in (222 coarse frames x 224 handles)'

    Parameters
    ----------
    request : dragon_planner.planner_requests.CoilInLimitRequest
        The checked request (any object with its ``pitch``, ``geometry`` and ``theta0``).

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Its work in placements, its peak memory, and how to ask for less.

    """
    travel = float(spiral.arc_length(request.theta0, spiral.spiral_b(request.pitch)))
    frames = travel / COARSE_TRAVEL + 1.0
    h = request.geometry.n_handles
    return Estimate(frames * h * CONTACT_PLACEMENTS, SEARCH_BYTES,
                    'a contact search over %.4g m of coil-in (%d coarse frames x %d handles)'
                    % (travel, frames, h),
                    'lower pitch (the coil-in from ring 16 is 804 m per metre of pitch)')
