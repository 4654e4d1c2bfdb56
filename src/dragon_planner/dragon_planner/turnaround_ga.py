"""
The turnaround S-curve: its length in closed form and a genetic search over its free parameters.

Free parameters of the S-curve (``dragon_kinematics.s_curve.s_curve``), every tangency kept:

* the entry radius r_e (m), 0 < r_e <= R (R = turnaround radius): the head leaves the coil-in
  spiral at A = the spiral point with |A| = r_e and rejoins the coil-out spiral at B = -A;
* the radius ratio k = R1 / R2 of the first arc to the second.

Length.  With N the unit normal at A towards the turn, the arcs touch when R1 + R2 =
-|A|^2 / (A . N), and both sweep the same angle phi (module docstring of ``s_curve``).  The
spiral crosses the circle |x| = r_e at the pitch angle gamma = atan(pitch / (2 pi r_e))
(tan gamma = b / r for r = b theta), i.e. A . N = -r_e cos gamma; then R1 + R2 =
r_e / cos gamma and cos phi = 1 + 2 (A . N) / (R1 + R2) = -cos 2 gamma, phi = pi - 2 gamma:

    L(r_e) = r_e (pi - 2 gamma) / cos gamma,   gamma = atan(pitch / (2 pi r_e)),

independent of k.  So with the tangent points on the turnaround circle (r_e = R, the contest's
curve) no choice of the arcs changes the length (13.621245 m for pitch 1.7, R = 4.5); only
moving the tangent points inward along the spirals shortens it, and dL/dr_e > 0.  What limits
that is collision: the tighter arcs swing the benches into each other.

Fitness (m, minimised): L(r_e) + lambda * penalty.  Two things rule a design out.  (1) The
chain must move continuously: the kinematics places each handle at the nearest chord root
behind its predecessor, and on tight arcs that root can vanish or a nearer one appear, so a
handle leaps along the path (``chain_jump``); penalty 1 m + the jump.  (2) No two
non-adjacent benches may touch: penalty max(0, -c_min), c_min the least signed clearance over
the fitness window (``min_clearance_over``); 1 m when the chain cannot be placed at all.
lambda (default 1000) exceeds the largest |dL/dc| so the penalised optimum sits on the
boundary.  The fitness window, by default from 10 s before the head enters the first arc to
60 s after, holds the head bench's pass along the inner benches, where every contact and
every jump of our scans happened; the plan found is then checked over the whole motion
(``whole_motion_window``: until the tail has left the S-curve).

Default request (``plan_turnaround()``): pitch 1.7 m, R = 4.5 m, the contest's question taken
literally: both tangent points on the turnaround circle (``entry_bounds`` = (R, R)) and the GA
free to adjust the arcs through the ratio k in [1, 3], the contest design (k =
``radius_ratio`` = 2) seeded into the first population.  Because the fitness uses the closed
form length, which is exactly ratio-free, no other design can beat the seeded one; the answer
is the contest curve (13.621245 m, continuous and collision-free over the whole motion) with
``can_shorten`` False and a flat ``best_length`` history (at k ~ 3 the chain even jumps).

Moving the tangent points inward is the other half of the answer and is opt-in
(``entry_bounds=(r_min, R)``): it shortens the turn until the chain stops moving
continuously, long before any contact: at k = 2 below r_e = 4.2772 m, at k = 1 below ~2.9 m
(length ~8.6 m instead of 13.62 m); contacts only begin near r_e ~ 1.97 m, where every ratio
tried already jumps.

The shortest curve over a box of designs without the GA (``method='bound'``; the default when
the entry radius is free).  With u = pitch / (2 pi), r_e / cos gamma = sqrt(r_e^2 + u^2) and

    L(r_e) = sqrt(r_e^2 + u^2) (pi - 2 atan(u / r_e)),

a product of two positive, strictly increasing functions of r_e (atan(u / r_e) < pi / 2
falls as r_e grows): L is strictly increasing and does not depend on the ratio.  Hence, over
entry_bounds [a, b] x ratio_bounds:
(1) any feasible design with r_e = a is optimal, however the other designs fare: no design
    of the box is shorter, and one evaluation proves it (tried at the requested ratio, then
    at RATIO_GRID ratios across ratio_bounds);
(2) otherwise the optimum is L(r*), r* the least feasible entry radius over the ratios.  At a
    fixed ratio feasibility is a threshold in r_e on every scan we made (infeasible below,
    feasible above: the arcs only tighten as r_e falls), and bisection finds it to
    ENTRY_TOLERANCE, a length within L' x 1e-5 m <= 4e-5 m (L' = (r_e (pi - 2 atan(u/r_e)) +
    2 u) / sqrt(r_e^2 + u^2) < pi + 2 u / r_e).  This part rests on that threshold, and over
    a range of ratios on their grid; the GA gives no guarantee at all.
The GA (``method='ga'``) stays as the paper's method, for comparison: with the entry radius in
[3.5, 4.5] m at ratio 1 it needs about 26 generations to come within 1e-4 m of what (1)
proves with one evaluation (``benchmarks/bench_planner.py``).
"""

import collections
from dataclasses import dataclass
import math
import threading
from typing import Callable, NamedTuple, Optional

from dragon_collision.contact_search import earliest_contact, min_clearance_over
from dragon_kinematics import contest
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError, place_chain
from dragon_kinematics.interrupt import checkpoint, Interrupted, stop_when
from dragon_kinematics.repeats import repeat_time
from dragon_kinematics.s_curve import s_curve
from dragon_kinematics.scenarios import turnaround
from dragon_kinematics.velocities import speeds_from_placement
import numpy as np

from .genetic import GAConfig, minimize
from .line_search import bisection, SearchResult

#: Types of the callbacks of ``plan_turnaround``: a stop check, a generation report.
StopCheck = Optional[Callable[[], bool]]
OnGeneration = Optional[Callable[[int, float, float], None]]

FITNESS_WINDOW = (-10.0, 60.0)
PENALTY_WEIGHT = 1000.0
#: Penalty (m of clearance) of a design whose chain cannot be placed on the curve.
UNPLACEABLE_PENALTY = 1.0
DEFAULT_RATIO_BOUNDS = (1.0, 3.0)
#: The bound method (module docstring): entry-radius tolerance of its bisection (m), and how
#: many ratios across ``ratio_bounds`` it tries besides the requested one.
ENTRY_TOLERANCE = 1e-5
RATIO_GRID = 5
METHODS = ('auto', 'bound', 'ga')


def _bounds(name, bounds, upper_limit=math.inf):
    try:
        lo, hi = (float(x) for x in bounds)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a pair of numbers, got {bounds!r}') from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f'{name} must be finite, got {bounds!r}')
    if not 0.0 < lo <= hi:
        raise ValueError(f'{name} must satisfy 0 < low <= high, got {bounds!r}')
    if hi > upper_limit:
        raise ValueError(f'{name} upper end {hi} exceeds {upper_limit}')
    return lo, hi


def s_curve_length(pitch: float, entry_radius: float) -> float:
    """Closed-form S-curve length (m) for ``pitch`` and ``entry_radius`` (m), any ratio."""
    pitch = positive('pitch', pitch)
    entry_radius = positive('entry_radius', entry_radius)
    gamma = math.atan(pitch / (2.0 * math.pi * entry_radius))
    return entry_radius * (math.pi - 2.0 * gamma) / math.cos(gamma)


def whole_motion_window(pitch: float, entry_radius: float, radius_ratio: float,
                        geometry: BenchGeometry = BenchGeometry()) -> tuple:
    """
    Time window (s, head speed 1 m/s) of the whole turnaround motion.

    From -100 s (the contest window's start: before it every bench is on the coil-in
    spiral) until 10 s after the tail rear handle has left the S-curve (then every bench
    is on the coil-out spiral).  The tail's exit time is found on the chain itself: the
    arc length behind the head is at least the sum of the links (arc >= chord), so we start
    there and step on until the tail's s passes the curve's end.
    """
    scenario = turnaround(pitch=pitch, head_speed=contest.HEAD_SPEED_M_S, geometry=geometry,
                          turnaround_radius=entry_radius, radius_ratio=radius_ratio)
    end = float(scenario.turnaround.total_length)
    t = float(np.sum(geometry.link_lengths())) + end
    for _ in range(100):
        tail = float(scenario.state(np.array([t])).s[-1, 0])
        if tail >= end:
            break
        t += end - tail + 0.1
    return (contest.TURNAROUND_WINDOW_S[0], t + 10.0)


#: Sampling step (s at 1 m/s) and tolerance (m) of the chain-continuity check.
JUMP_STEP = 0.05
JUMP_TOL = 0.02


def chain_jump(scenario, window: tuple, step: float = JUMP_STEP) -> tuple:
    """
    Largest discontinuity (m) of any handle's path position over ``window`` (s).

    The kinematics places each handle at the NEAREST chord root behind the one in front.  On
    tight S-curves that root can vanish or a nearer one appear, and the handle then jumps
    along the path (e.g. pitch 1.7, entry radius 3 m, ratio 2: the head bench's rear handle
    jumps 3.6 m at t ~ 10.9 s): a configuration the rigid dragon cannot move through.  On a
    grid of ``step`` the change of each handle's s must match step x its mean signed speed up
    to second order; returns (excess m, handle, time s) of the worst sample.  Every handle is
    sampled up to ``repeat_time``, then handles 0 to 2 only: a later handle's motion repeats
    an earlier one's (``dragon_kinematics.repeats``), jumps included.  Raises ChainError when
    the chain cannot be placed.
    """
    times = np.arange(window[0], window[1] + 0.5 * step, step)
    split = int(np.searchsorted(times, repeat_time(scenario, times[0], times[-1])))
    links = scenario.geometry.link_lengths()
    worst = (-math.inf, 0, float(times[0]))
    for part, n_links in ((times[:split + 1], links.size), (times[split:], 2)):
        if part.size < 2:
            continue
        placed = place_chain(scenario.path, scenario.head_s(part), links[:n_links])
        signed = speeds_from_placement(placed, scenario.head_speed)
        excess = np.abs(np.diff(placed.s, axis=1)
                        - 0.5 * step * (signed[:, 1:] + signed[:, :-1]))
        k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        if excess[k, j] > worst[0]:
            worst = (float(excess[k, j]), int(k), float(part[j]))
    return worst


@dataclass(frozen=True)
class DesignEvaluation:
    """
    One S-curve design and its fitness.

    entry_radius (m), radius_ratio; length (m); min_clearance (m, least clearance over the
    window; -inf when unplaceable); penalty (m); fitness (m); placeable; max_jump (m, the
    ``chain_jump`` excess; inf when unplaceable) and continuous (max_jump <= JUMP_TOL);
    clearance_proven: the least clearance's certified lower bound (``MinClearance``) is
    positive, so no contact happens in the window (the whole-motion check skips it).
    """

    entry_radius: float
    radius_ratio: float
    length: float
    min_clearance: float
    penalty: float
    fitness: float
    placeable: bool
    max_jump: float = 0.0
    continuous: bool = True
    clearance_proven: bool = False


def evaluate_design(pitch: float, entry_radius: float, radius_ratio: float,
                    window: tuple = FITNESS_WINDOW, penalty_weight: float = PENALTY_WEIGHT,
                    geometry: BenchGeometry = BenchGeometry(),
                    tol: float = 1e-4) -> DesignEvaluation:
    """
    Fitness of one design (module docstring); ValueError for an impossible curve.

    Penalty = max(0, -c_min) + the chain jump (m) when the chain is not continuous (the
    clearance is then not computed: such a design is out anyway), or UNPLACEABLE_PENALTY.

    The contest design scores its length, r (pi - 2 gamma) / cos gamma with gamma =
    atan(pitch / 2 pi r), unpenalised: its chain moves continuously and no two benches touch.

    >>> design = evaluate_design(1.7, 4.5, 2.0)
    >>> gamma = math.atan(1.7 / (2.0 * math.pi * 4.5))
    >>> round(design.fitness, 9), round(4.5 * (math.pi - 2.0 * gamma) / math.cos(gamma), 9)
    (13.621244907, 13.621244907)
    >>> design.penalty, design.continuous, design.min_clearance > 0.0
    (0.0, True, True)
    """
    s_curve(pitch, entry_radius, radius_ratio)           # validates; raises if no fit
    length = s_curve_length(pitch, entry_radius)          # exactly ratio-free
    jump, proven = math.inf, False
    try:
        scenario = turnaround(pitch=pitch, head_speed=contest.HEAD_SPEED_M_S, geometry=geometry,
                              turnaround_radius=entry_radius, radius_ratio=radius_ratio)
        jump = chain_jump(scenario, window)[0]
        if jump > JUMP_TOL:
            c_min, penalty, placeable = math.nan, UNPLACEABLE_PENALTY + jump, True
        else:
            least = min_clearance_over(scenario, window[0], window[1], tol=tol)
            c_min, proven = float(least.value), bool(least.lower_bound > 0.0)
            penalty, placeable = max(0.0, -c_min), True
    except ChainError:
        c_min, penalty, placeable = -math.inf, UNPLACEABLE_PENALTY, False
    return DesignEvaluation(float(entry_radius), float(radius_ratio), length, c_min, penalty,
                            length + penalty_weight * penalty, placeable, jump,
                            bool(jump <= JUMP_TOL), proven)


def design_feasible(pitch: float, entry_radius: float, radius_ratio: float,
                    window: tuple = FITNESS_WINDOW,
                    geometry: BenchGeometry = BenchGeometry(),
                    contact_free: Optional[tuple] = None) -> bool:
    """
    Feasible design over ``window``: the chain is continuous and no non-adjacent contact.

    The contact part is certified (``earliest_contact``); continuity is sampled
    (``chain_jump``).  ``contact_free``: a sub-window (s) already certified free of contacts
    (``DesignEvaluation.clearance_proven``), whose contact search is not repeated.
    """
    try:
        scenario = turnaround(pitch=pitch, head_speed=contest.HEAD_SPEED_M_S, geometry=geometry,
                              turnaround_radius=entry_radius, radius_ratio=radius_ratio)
        if chain_jump(scenario, window)[0] > JUMP_TOL:
            return False
        return all(earliest_contact(scenario, t0, t1) is None
                   for t0, t1 in _outside(window, contact_free))
    except ChainError:
        return False


def _outside(window, inner):
    """Return the parts of ``window`` (s) outside ``inner`` (None: nothing left out), in order."""
    if inner is None:
        return [tuple(window)]
    parts = [(window[0], min(window[1], inner[0])), (max(window[0], inner[1]), window[1])]
    return [(t0, t1) for t0, t1 in parts if t1 > t0]


def smallest_entry_radius(pitch: float = contest.TURNAROUND_PITCH_M,
                          radius_ratio: float = contest.RADIUS_RATIO, lower: float = 1.5,
                          upper: float = contest.TURNAROUND_RADIUS_M, tolerance: float = 1e-5,
                          window: tuple = FITNESS_WINDOW,
                          geometry: BenchGeometry = BenchGeometry()) -> SearchResult:
    """
    Deterministic optimum at a fixed ratio: bisection on ``design_feasible`` in r_e (m).

    Assumes infeasible below and feasible above on [lower, upper] (check with a scan; at
    ratio 2 the limit is chain continuity, r_e = 4.2772 m); the S-curve length there is
    ``s_curve_length(pitch, result.upper)``.
    """
    return bisection(lambda r: design_feasible(pitch, r, radius_ratio, window, geometry),
                     lower, upper, tolerance)


@dataclass(frozen=True)
class TurnaroundDesign:
    """
    Result of ``plan_turnaround``.

    arcs: (arc1, arc2) of the best S-curve (``dragon_kinematics.s_curve.Arc``); curve: its
    SCurve; entry_radius (m), radius_ratio; total_length (m); min_clearance (m, over the
    fitness window); collision_free: the chain moves continuously (``chain_jump``) and no
    contact happens over the whole motion (certified by ``earliest_contact`` over
    ``checked_window``); best_fitness / best_length: per generation
    (m); mean_fitness: population mean per generation (m); generations, evaluations;
    converged / stopped (GA flags); reference_length: the contest curve (entry on the
    turnaround circle), the same for every ratio; can_shorten: collision-free and shorter
    than the reference by more than 1 um.  seed_optimal: the requested design itself is
    the answer, proven optimal (entry radius fixed, so every design has its length, and it
    is feasible; the GA did not run: generations 0); ratio_note: why the requested
    radius_ratio was not kept ('' when it was); verified: the whole-motion check ran to its
    end (False when ``verify_stop`` cut it short: ``checked_window`` is then the fitness
    window).  method: 'ga' or 'bound' (the search that ran; 'ga' too for a seed_optimal
    answer); proven_optimal: no design in the bounds is shorter (seed_optimal, or the bound
    method's design at the lower entry bound).

    The contest's curve, tangent to the 4.5 m circle, is the reference itself (every ratio
    gives that length), so it cannot be shortened; it keeps the requested R1 / R2 = 2:

    >>> design = plan_turnaround(population=3, generations=1, verify=False)
    >>> round(design.total_length, 9) == round(design.reference_length, 9), design.can_shorten
    (True, False)
    >>> round(design.arcs[0].radius / design.arcs[1].radius, 12), design.generations
    (2.0, 0)
    """

    arcs: tuple
    curve: object
    entry_radius: float
    radius_ratio: float
    total_length: float
    min_clearance: float
    collision_free: bool
    checked_window: tuple
    best_fitness: tuple
    best_length: tuple
    mean_fitness: tuple
    generations: int
    evaluations: int
    converged: bool
    stopped: bool
    reference_length: float
    can_shorten: bool
    seed_optimal: bool = False
    ratio_note: str = ''
    verified: bool = True
    method: str = 'ga'
    proven_optimal: bool = False


def ratio_range(radius_ratio: float, ratio_bounds: Optional[tuple] = None) -> tuple:
    """
    Return the GA's range of R1 / R2, which always holds the requested ``radius_ratio`` k.

    ``ratio_bounds`` as given (ValueError unless it holds k), by default DEFAULT_RATIO_BOUNDS
    widened to k: [min(1, k), max(3, k)].
    """
    if ratio_bounds is None:
        return (min(DEFAULT_RATIO_BOUNDS[0], radius_ratio),
                max(DEFAULT_RATIO_BOUNDS[1], radius_ratio))
    low, high = _bounds('ratio_bounds', ratio_bounds)
    if not low <= radius_ratio <= high:
        raise ValueError(f'radius_ratio {radius_ratio!r} lies outside ratio_bounds '
                         f'[{low!r}, {high!r}]: the requested design must be one the GA can '
                         f'keep')
    return low, high


def infeasibility(design: DesignEvaluation) -> str:
    """Why a design is ruled out over the fitness window ('' when it is not), in words."""
    if not design.placeable:
        return 'the chain cannot be placed on its S-curve'
    if not design.continuous:
        return ('the chain does not move continuously on it: a handle leaps %.3g m along the '
                'path (more than %g m)' % (design.max_jump, JUMP_TOL))
    if design.penalty > 0.0:
        return 'two benches touch on it (least clearance %.3g m)' % design.min_clearance
    return ''


class DesignCache:
    """
    Design evaluations and whole-motion verdicts kept across ``plan_turnaround`` calls.

    Both are deterministic functions of their arguments (every one of them is in the key),
    so a caller that plans again for the same dragon (the planner node, for each request and
    for its start-up plan) reuses them.  At most ``size`` of each are kept (least recently
    used dropped); thread-safe: a design being evaluated in another thread is waited for, not
    evaluated twice (a request right after the node's start waits for its start-up plan).

    >>> designs = DesignCache()
    >>> first = designs.evaluate(1.7, 4.5, 2.0)
    >>> designs.evaluate(1.7, 4.5, 2.0) is first, len(designs)
    (True, 1)
    """

    def __init__(self, size=4096):
        self._size = size
        self._lock = threading.Lock()
        self._evaluations = collections.OrderedDict()
        self._motions = collections.OrderedDict()
        self._pending = {}          # (table, key) -> Event set when its computation ends

    def __len__(self):
        """Return how many evaluations are kept."""
        return len(self._evaluations)

    def evaluate(self, pitch, entry_radius, radius_ratio, window=FITNESS_WINDOW,
                 penalty_weight=PENALTY_WEIGHT, geometry=BenchGeometry(), tol=1e-4):
        """Return ``evaluate_design`` of these arguments, evaluated once."""
        key = (float(pitch), float(entry_radius), float(radius_ratio),
               tuple(float(t) for t in window), float(penalty_weight), geometry, float(tol))
        return self._once(self._evaluations, key, lambda: evaluate_design(*key))

    def motion(self, key, compute):
        """Return the whole-motion verdict of ``key`` (``_verified``), ``compute()`` once."""
        return self._once(self._motions, key, compute)

    def _once(self, table, key, compute):
        """Return table[key], computing it here unless another thread is (then wait)."""
        while True:
            with self._lock:
                if key in table:
                    table.move_to_end(key)
                    return table[key]
                running = self._pending.get((id(table), key))
                if running is None:
                    running = self._pending[(id(table), key)] = threading.Event()
                    break
            running.wait()      # computed elsewhere: kept then, or failed (try it here)
        try:
            value = compute()
            with self._lock:
                table[key] = value
                while len(table) > self._size:
                    table.popitem(last=False)
            return value
        finally:
            with self._lock:
                del self._pending[(id(table), key)]
            running.set()


class _Evaluations:
    """Designs evaluated once each (keyed by (entry radius, ratio)), through a DesignCache."""

    def __init__(self, pitch, window, penalty_weight, geometry, designs=None):
        self._args = (window, penalty_weight, geometry)
        self.pitch = pitch
        self.designs = DesignCache() if designs is None else designs
        self.cache = {}

    def __call__(self, x):
        key = (float(x[0]), float(x[1]))
        if key not in self.cache:
            self.cache[key] = self.designs.evaluate(self.pitch, key[0], key[1], *self._args)
        return self.cache[key]


def _verified(pitch, design, window, geometry, verify, verify_stop, cache=None):
    """
    (collision_free, checked_window, verified) of a design over the whole motion.

    Without ``verify`` (or for a design already ruled out) the fitness window's verdict; a
    ``verify_stop`` that fires during the check leaves that verdict, ``verified`` False.  The
    fitness window is searched for contacts again only when its evaluation did not prove it
    free of them.  ``cache``: a DesignCache that keeps the verdict.
    """
    free = design.placeable and design.continuous and design.min_clearance > 0.0
    if not (verify and free):
        return free, window, True
    key = (float(pitch), design.entry_radius, design.radius_ratio, tuple(window), geometry,
           design.clearance_proven)
    cache = DesignCache() if cache is None else cache
    with stop_when(verify_stop, 'verify_stop') as scope:
        try:
            return cache.motion(key, lambda: _whole_motion(pitch, design, window,
                                                           geometry)) + (True,)
        except Interrupted as error:
            if scope is None or error.scope is not scope:
                raise
            return free, window, False


def _whole_motion(pitch, design, window, geometry):
    """Return (collision_free, checked window) of ``design`` over the whole motion."""
    checked = whole_motion_window(pitch, design.entry_radius, design.radius_ratio, geometry)
    checked = (min(checked[0], window[0]), max(checked[1], window[1]))
    return design_feasible(pitch, design.entry_radius, design.radius_ratio, checked, geometry,
                           window if design.clearance_proven else None), checked


def check_design(pitch: float, entry_radius: float, radius_ratio: float,
                 geometry: BenchGeometry = BenchGeometry(),
                 designs: Optional[DesignCache] = None) -> tuple:
    """
    Evaluate a design and check its whole motion as ``plan_turnaround`` does.

    Returns (DesignEvaluation over the fitness window, collision_free over the whole motion,
    checked window (s)); both kept in ``designs``, so a plan_turnaround request for this
    design then answers from them (the planner node's start-up plan).

    >>> design, free, checked = check_design(1.7, 4.5, 2.0)
    >>> design.penalty, free, checked[0]
    (0.0, True, -100.0)
    """
    designs = DesignCache() if designs is None else designs
    design = designs.evaluate(pitch, entry_radius, radius_ratio, geometry=geometry)
    free, checked, _ = _verified(float(pitch), design, _bounds_window(FITNESS_WINDOW),
                                 geometry, True, None, designs)
    return design, free, checked


def plan_turnaround(pitch: float = contest.TURNAROUND_PITCH_M,
                    turnaround_radius: float = contest.TURNAROUND_RADIUS_M,
                    radius_ratio: float = contest.RADIUS_RATIO, population: int = 8,
                    generations: int = 8, seed: int = 0, on_generation: OnGeneration = None,
                    should_stop: StopCheck = None, entry_bounds: Optional[tuple] = None,
                    ratio_bounds: Optional[tuple] = None, penalty_weight: float = PENALTY_WEIGHT,
                    window: tuple = FITNESS_WINDOW, geometry: BenchGeometry = BenchGeometry(),
                    verify: bool = True, config: Optional[GAConfig] = None,
                    verify_stop: StopCheck = None, designs: Optional[DesignCache] = None,
                    method: str = 'auto') -> TurnaroundDesign:
    """
    Search the shortest collision-free S-curve with the GA (module docstring).

    The requested design (entry radius = the upper end of ``entry_bounds``, ratio
    ``radius_ratio``) comes first: with the entry radius fixed (the default) every design has
    its length (closed form, ratio-free), so a feasible one is optimal and is the answer
    (``seed_optimal``; the GA does not run).  Otherwise the GA searches from it (seeded into
    its first population) and ``ratio_note`` says why the requested ratio was not kept.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius R (m) of the turnaround circle.
    radius_ratio : float
        R1 / R2 of the requested (reference) design; it always lies in the GA's ratio range.
    population, generations, seed : int
        GA size, generation cap and the seed of its random generator (same seed, same answer).
    on_generation, should_stop : callable, optional
        ``on_generation(generation, best_length m, best_fitness m)`` after each generation
        (once, generation 0, for a seed_optimal answer); ``should_stop()``: a stop check
        (``dragon_kinematics.interrupt``) polled between generations, between design
        evaluations and inside them: True ends the search with the best so far (``stopped``;
        the requested design is always evaluated first).
    entry_bounds, ratio_bounds : tuple
        Ranges of the entry radius (m; default (R, R): tangent points on the circle, the
        contest's question) and of R1 / R2 (default ``ratio_range``; equal ends fix a value;
        given bounds must hold ``radius_ratio``).
    penalty_weight, window : float, tuple
        Weight (m per m) of the clearance penalty in the fitness; the time window (s) over
        which a design's clearance is scored.
    geometry : BenchGeometry
        The benches.
    verify : bool
        Check the result over the whole motion (``collision_free``, ``checked_window``).
    config : GAConfig, optional
        Overrides the GA settings (population and generations then come from it).
    verify_stop : callable, optional
        A stop check of the whole-motion check: True ends it, the answer keeps the fitness
        window's verdict (``verified`` False).
    designs : DesignCache, optional
        Evaluations and whole-motion verdicts to reuse and keep (the same answer, sooner).
    method : {'auto', 'bound', 'ga'}
        The search when the requested design is not the answer: 'bound' (module docstring:
        the lower entry bound, then bisection; proven optimal at the bound), 'ga' (the
        paper's genetic algorithm), 'auto': 'bound' when the entry radius is free, else 'ga'
        (every design then has the same length; the GA looks for a feasible ratio).

    Returns
    -------
    TurnaroundDesign
        The best S-curve, its length and clearance, and the GA's history.

    Raises
    ------
    ValueError
        Non-finite or non-positive sizes, bounds outside the circle, bad GA settings.

    Examples
    --------
    The length of the tangent S-curve does not depend on the ratio, so the requested contest
    design (feasible) is the answer: 13.621245 m (the closed form R (pi - 2 atan(1 / theta))
    in test_turnaround_ga.py):

    >>> design = plan_turnaround(population=3, generations=1, verify=False)
    >>> round(design.total_length, 6), design.entry_radius, design.seed_optimal
    (13.621245, 4.5, True)

    """
    request = _checked_request(pitch, turnaround_radius, radius_ratio, population, generations,
                               seed, entry_bounds, ratio_bounds, penalty_weight, window, config)
    if method not in METHODS:
        raise ValueError(f'method must be one of {METHODS}, got {method!r}')
    search = _Planning(request, geometry, verify, verify_stop, on_generation, designs)
    answer = search.requested_answer()      # outside should_stop: a stop answers at least it
    if answer is not None:
        return answer
    free_entry = request.entry_bounds[0] < request.entry_bounds[1]
    if method == 'bound' or (method == 'auto' and free_entry):
        return search.bound_answer(should_stop)
    return search.ga_answer(should_stop)


class _Request(NamedTuple):
    """A ``plan_turnaround`` request, checked: floats, (low, high) bounds, the GA settings."""

    pitch: float
    turnaround_radius: float
    radius_ratio: float
    entry_bounds: tuple
    ratio_bounds: tuple
    penalty_weight: float
    window: tuple
    seed: int
    config: GAConfig

    @property
    def requested(self):
        """Return the requested design (entry radius m, ratio): the upper entry bound, k."""
        return (self.entry_bounds[1], self.radius_ratio)


def _checked_request(pitch, turnaround_radius, radius_ratio, population, generations, seed,
                     entry_bounds, ratio_bounds, penalty_weight, window, config):
    """Check ``plan_turnaround``'s arguments (ValueError naming the first bad one): _Request."""
    pitch = positive('pitch', pitch)
    turnaround_radius = positive('turnaround_radius', turnaround_radius)
    radius_ratio = positive('radius_ratio', radius_ratio)
    if entry_bounds is None:
        entry_bounds = (turnaround_radius, turnaround_radius)
    entry_bounds = _bounds('entry_bounds', entry_bounds, turnaround_radius)
    ratio_bounds = ratio_range(radius_ratio, ratio_bounds)
    penalty_weight = positive('penalty_weight', penalty_weight)
    window = _bounds_window(window)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f'seed must be a non-negative integer, got {seed!r}')
    if config is None:
        config = GAConfig.for_population(population, generations, patience=3)
    config.validate()
    return _Request(pitch, turnaround_radius, radius_ratio, entry_bounds, ratio_bounds,
                    penalty_weight, window, int(seed), config)


class _Planning:
    """
    One ``plan_turnaround`` run: the requested design evaluated, then its answer or the GA's.

    ``evaluate`` evaluates each design once; ``note`` says why the requested design is ruled
    out ('' while it is not).
    """

    def __init__(self, request, geometry, verify, verify_stop, on_generation, designs=None):
        self.request, self.geometry = request, geometry
        self.verify, self.verify_stop, self.on_generation = verify, verify_stop, on_generation
        self.evaluate = _Evaluations(request.pitch, request.window, request.penalty_weight,
                                     geometry, designs)
        self.seeded = self.evaluate(request.requested)
        self.note = infeasibility(self.seeded)

    def verified(self, design):
        """Return ``_verified`` of ``design``: (collision_free, checked_window, verified)."""
        return _verified(self.request.pitch, design, self.request.window, self.geometry,
                         self.verify, self.verify_stop, self.evaluate.designs)

    def design(self, best, verdict, history, run, seed_optimal=False, ratio_note='',
               method='ga', proven=False):
        """Return the TurnaroundDesign of ``best``; history: (best fitness, lengths, means)."""
        return _design(self.request.pitch, self.request.turnaround_radius, best, verdict,
                       self.evaluate, *history, run, seed_optimal, ratio_note, method, proven)

    def requested_answer(self):
        """
        Return the requested design as the answer when it is proven optimal, else None.

        Proven: the entry radius is fixed and the design feasible over the fitness window and
        over the whole motion.  A whole-motion check cut short by ``verify_stop`` answers it
        too (``verified`` False); a contact found there goes into ``note``.
        """
        low, high = self.request.entry_bounds
        seeded = self.seeded
        if low != high or self.note:
            return None
        free, checked, verified = self.verified(seeded)
        if verified and not free:
            self.note = ('benches touch on it after the fitness window (the whole motion was '
                         'checked)')
            return None
        if self.on_generation is not None:
            self.on_generation(0, seeded.length, seeded.fitness)
        return self.design(seeded, (free, checked, verified),
                           ((seeded.fitness,), (seeded.length,), (seeded.fitness,)),
                           (0, False, not verified), seed_optimal=free and verified)

    def ga_answer(self, should_stop):
        """Run the GA from the requested design (``should_stop`` as in ``minimize``): its best."""
        request, evaluate = self.request, self.evaluate
        best_lengths = []

        def report(generation, best, best_fit):
            best_lengths.append(evaluate(best).length)
            if self.on_generation is not None:
                self.on_generation(generation, best_lengths[-1], best_fit)

        result = minimize(lambda x: evaluate(x).fitness,
                          [request.entry_bounds[0], request.ratio_bounds[0]],
                          [request.entry_bounds[1], request.ratio_bounds[1]], request.config,
                          seed=request.seed, on_generation=report, should_stop=should_stop,
                          initial=np.array([request.requested]))
        best = evaluate(result.best)
        if len(best_lengths) < len(result.best_history):    # a generation cut short
            best_lengths.append(best.length)
        note = ''
        if best.radius_ratio != request.radius_ratio:
            note = 'radius_ratio %g was not kept: %s' % (
                request.radius_ratio, self.note or 'the GA found a better design')
        return self.design(best, self.verified(best),
                           (result.best_history, tuple(best_lengths), result.mean_history),
                           (result.generations, result.converged, result.stopped),
                           ratio_note=note)

    def bound_answer(self, should_stop):
        """
        Return the shortest feasible design by the bound method (module docstring).

        Each design evaluated reports as a 'generation' (``on_generation``) with the best
        feasible length so far; ``should_stop`` ends the search with the best so far (the
        requested design when none was feasible).
        """
        search = _BoundSearch(self, should_stop)
        with stop_when(should_stop, 'should_stop') as scope:
            try:
                search.run()
            except Interrupted as error:
                if scope is None or error.scope is not scope:
                    raise
                search.stopped = True
        best = search.best if search.best is not None else self.seeded
        note = ''
        if best.radius_ratio != self.request.radius_ratio:
            note = 'radius_ratio %g was not kept: %s' % (
                self.request.radius_ratio, self.note or 'a shorter design needs another ratio')
        history = tuple(search.lengths) or (best.length,)
        fitness = tuple(search.fitness) or (best.fitness,)
        return self.design(best, self.verified(best), (fitness, history, fitness),
                           (len(search.lengths), not search.stopped, search.stopped),
                           ratio_note=note, method='bound', proven=search.proven)


class _BoundSearch:
    """
    The bound method's steps (module docstring) on a ``_Planning``: best, proven, history.

    ``best``: the shortest feasible design found (None: none yet); ``proven``: it lies at the
    lower entry bound; ``lengths`` / ``fitness``: the best length and fitness after each
    design evaluated.
    """

    def __init__(self, planning, should_stop):
        self.planning, self.should_stop = planning, should_stop
        self.best, self.proven, self.stopped = None, False, False
        self.lengths, self.fitness = [], []
        request = planning.request
        low, high = request.ratio_bounds
        grid = np.linspace(low, high, RATIO_GRID) if high > low else np.array([low])
        self.ratios = [request.radius_ratio] + [float(k) for k in grid
                                                if float(k) != request.radius_ratio]

    def feasible(self, entry_radius, ratio):
        """Evaluate one design; keep it when it is feasible and shorter than the best."""
        checkpoint()
        design = self.planning.evaluate((entry_radius, ratio))
        ok = not infeasibility(design) and design.min_clearance > 0.0
        if ok and (self.best is None or design.length < self.best.length):
            self.best = design
        shown = self.best if self.best is not None else design
        self.lengths.append(shown.length)
        self.fitness.append(shown.fitness)
        if self.planning.on_generation is not None:
            self.planning.on_generation(len(self.lengths) - 1, shown.length, shown.fitness)
        return ok

    def run(self):
        """At the lower entry bound (proof), else by bisection of each ratio's threshold."""
        low, high = self.planning.request.entry_bounds
        for ratio in self.ratios:
            if self.feasible(low, ratio):
                self.proven = True
                return
        for ratio in self.ratios:
            if (self.best is not None and self.best.entry_radius <= low + ENTRY_TOLERANCE) \
                    or not self.feasible(high, ratio):
                continue
            upper = high if self.best is None else min(high, self.best.entry_radius)
            bisection(lambda r: self.feasible(r, ratio), low, upper, ENTRY_TOLERANCE)


def _design(pitch, turnaround_radius, best, verdict, evaluate, best_fitness, best_lengths,
            mean_fitness, run, seed_optimal=False, ratio_note='', method='ga', proven=False):
    """Build the TurnaroundDesign of ``best`` (verdict: ``_verified``; run: GA flags)."""
    collision_free, checked, verified = verdict
    curve = s_curve(pitch, best.entry_radius, best.radius_ratio)
    reference_length = s_curve_length(pitch, turnaround_radius)
    generations, converged, stopped = run
    return TurnaroundDesign(
        arcs=(curve.arc1, curve.arc2), curve=curve, entry_radius=best.entry_radius,
        radius_ratio=best.radius_ratio, total_length=float(curve.total_length),
        min_clearance=best.min_clearance, collision_free=bool(collision_free),
        checked_window=tuple(checked), best_fitness=tuple(best_fitness),
        best_length=tuple(best_lengths), mean_fitness=tuple(mean_fitness),
        generations=generations, evaluations=len(evaluate.cache), converged=bool(converged),
        stopped=bool(stopped), reference_length=reference_length,
        can_shorten=bool(collision_free and curve.total_length < reference_length - 1e-6),
        seed_optimal=bool(seed_optimal), ratio_note=ratio_note, verified=bool(verified),
        method=method, proven_optimal=bool(proven or seed_optimal))


def _bounds_window(window):
    try:
        t0, t1 = (float(x) for x in window)
    except (TypeError, ValueError):
        raise ValueError(f'window must be a pair of times, got {window!r}') from None
    if not (math.isfinite(t0) and math.isfinite(t1)) or not t0 < t1:
        raise ValueError(f'window must be finite with start < end, got {window!r}')
    return t0, t1
