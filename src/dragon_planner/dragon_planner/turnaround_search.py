"""
The shortest collision-free turnaround: the requested design, the bound method or the GA.

A request (``turnaround_requests.TurnaroundRequest``) asks for a shape of n arcs: an entry radius
in ``entry_bounds`` (default (R, R): tangent points on the turnaround circle, the contest's
question taken literally) and the arcs' relative radii in ``ratio_bounds``; each design is
scored by ``turnaround_design.evaluate_design``.

The requested design comes first. With two arcs and the entry radius fixed every design has
the same length (the closed form is ratio-free), so a feasible requested design is optimal and
is the answer (the contest's: 13.621245 m, continuous and collision-free over the whole motion,
``can_shorten`` False; the GA does not run).

The shortest two-arc curve over a box of designs without the GA (``method='bound'``, the
default when the entry radius is free; ``turnaround_bound``, proven optimal at the lower entry
bound).

The genetic algorithm (``method='ga'``, ``genetic.minimize``; the genome is the entry radius
and the n - 1 radius ratios) searches every other request: a third arc makes the length depend
on the ratios (with the tangent points still on the circle, radii 2 : 3 : 1 of a clockwise
turn shared by the first two arcs give 12.64 m), where no bound holds; it stays, too, as the
paper's method (about 26 generations to come within 1e-4 m of what the bound method proves with
one evaluation, ``benchmarks/bench_planner.py``). Every answer is then checked over the whole
motion. Lengths m.
"""

from dataclasses import dataclass
from typing import Callable, Optional

from dragon_kinematics import contest
from dragon_kinematics.interrupt import Interrupted, stop_when
from dragon_kinematics.request_budget import Estimate
from dragon_kinematics.turnaround_shape import turnaround_curve, TurnaroundShape
import numpy as np

from .design_cache import DesignCache
from .genetic import minimize
from .turnaround_bound import BoundSearch
from .turnaround_design import design_length, FITNESS_WINDOW, infeasibility, s_curve_length
from .turnaround_design import ShapeRadii
from .turnaround_requests import turnaround_request
from .turnaround_verdict import verified

__all__ = ['ga_reserve_s', 'plan_turnaround', 'turnaround_estimate']

#: Types of the callbacks of ``plan_turnaround``: a stop check, a generation report.
StopCheck = Optional[Callable[[], bool]]
OnGeneration = Optional[Callable[[int, float, float], None]]

# What a request costs, for the request budgets (``turnaround_estimate``), in placements and
# bytes:
#: One design's fitness (continuity sampled every 0.05 s, clearance over the fitness
#: window): measured 0.04-0.6 s at 1.5e6 placements/s.
DESIGN_PLACEMENTS = 6e5
#: The fewest placements a design evaluation took (for the count the time bound admits).
DESIGN_PLACEMENTS_MIN = 5e4
#: The whole-motion check, per second of its window (measured 1230-2150).
VERIFY_PLACEMENTS_PER_S = 2500.0
#: Working memory of one design evaluation (measured at most 28 MB) and of one cached result.
DESIGN_BYTES = 64 * 2 ** 20
CACHE_ENTRY_BYTES = 1024
#: Seconds of the motion before the S-curve and after the tail left it (whole_motion_window).
VERIFY_MARGIN_S = -contest.TURNAROUND_WINDOW_S[0] + 10.0


@dataclass(frozen=True)
class TurnaroundDesign(ShapeRadii):
    """
    Result of ``plan_turnaround``.

    arcs (the ``Arc`` pieces) and curve (the ``TurnaroundCurve``) of the best design, shape
    (its ``TurnaroundShape``), entry_radius (m), radius_ratio (R1 / R2 of the first two arcs);
    total_length (m); min_clearance (m, over the fitness window); collision_free: the chain
    moves continuously and no contact happens over the whole motion (certified over
    ``checked_window``); best_fitness / best_length / mean_fitness: per generation (m);
    generations, evaluations; converged / stopped (GA flags); reference_length: the two-arc
    S-curve entering at the circle; can_shorten: collision-free and shorter than the reference
    by more than 1 um; seed_optimal: the requested design is the answer, proven optimal;
    ratio_note: why the requested ratios were not kept ('' when they were); verified: the
    whole-motion check ran to its end; method: 'ga' or 'bound'; proven_optimal: no design in
    the bounds is shorter.

    The contest's curve, tangent to the 4.5 m circle, is the reference itself, so it cannot be
    shortened; it keeps the requested R1 / R2 = 2:

    >>> design = plan_turnaround(population=3, generations=1, verify=False)
    >>> round(design.total_length, 9) == round(design.reference_length, 9), design.can_shorten
    (True, False)
    >>> round(design.arcs[0].radius / design.arcs[1].radius, 12), design.generations
    (2.0, 0)
    """

    arcs: tuple
    curve: object
    shape: TurnaroundShape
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


class _Evaluations:
    """Designs (entry radius, ratios...) evaluated once each, through a DesignCache."""

    def __init__(self, request, geometry, designs=None):
        self.request, self.geometry = request, geometry
        self.designs = DesignCache() if designs is None else designs
        self.cache = {}

    def __call__(self, x):
        key = tuple(float(v) for v in x)
        if key not in self.cache:
            request = self.request
            shape = TurnaroundShape(key[0], key[1:], request.sweep_weights)
            self.cache[key] = self.designs.evaluate(
                request.pitch, shape, request.window, request.penalty_weight, self.geometry,
                circle=request.turnaround_radius)
        return self.cache[key]


def plan_turnaround(request=None, on_generation: OnGeneration = None,
                    should_stop: StopCheck = None, verify: bool = True,
                    verify_stop: StopCheck = None, designs: Optional[DesignCache] = None,
                    method: str = 'auto', **arguments) -> TurnaroundDesign:
    """
    Search the shortest collision-free turnaround (module docstring).

    Parameters
    ----------
    request : turnaround_requests.TurnaroundRequest, optional
        The checked request (its benches too); else built from ``arguments``.
    on_generation, should_stop : callable, optional
        ``on_generation(generation, best_length m, best_fitness m)`` after each generation
        (once, generation 0, for a seed_optimal answer); ``should_stop()``: a stop check
        (``dragon_kinematics.interrupt``): True ends the search with the best so far
        (``stopped``; the requested design is always evaluated first).
    verify : bool
        Check the result over the whole motion (``collision_free``, ``checked_window``).
    verify_stop : callable, optional
        A stop check of the whole-motion check: True leaves the fitness window's verdict
        (``verified`` False).
    designs : DesignCache, optional
        Evaluations and whole-motion verdicts to reuse and keep.
    method : {'auto', 'bound', 'ga'}
        'bound' (two arcs only), 'ga', or 'auto': 'bound' for two arcs with a free entry
        radius, else 'ga'.
    **arguments
        The request's fields when ``request`` is None (``turnaround_request``: pitch,
        radius_ratio(s), sweep_weights, geometry...).

    Returns
    -------
    TurnaroundDesign
        The best design, its length and clearance, and the search's history.

    Raises
    ------
    ValueError
        A bad request (``turnaround_request``), or 'bound' for more than two arcs.

    Examples
    --------
    Two tangent arcs' length does not depend on their ratio, so the requested contest design
    (feasible) is the answer: 13.621245 m (the closed form in test_turnaround_search.py):

    >>> design = plan_turnaround(population=3, generations=1, verify=False)
    >>> round(design.total_length, 6), design.entry_radius, design.seed_optimal
    (13.621245, 4.5, True)

    """
    request = turnaround_request(**arguments) if request is None else request
    if method not in ('auto', 'bound', 'ga') or (method == 'bound' and not request.ratio_free):
        raise ValueError(f"method must be one of ('auto', 'bound', 'ga') ('bound': two arcs, a "
                         f'third makes the length depend on the ratios), got {method!r}')
    search = _Planning(request, request.geometry, verify, verify_stop, on_generation, designs)
    answer = search.requested_answer()      # outside should_stop: a stop answers at least it
    if answer is not None:
        return answer
    free_entry = request.entry_bounds[0] < request.entry_bounds[1]
    if method == 'bound' or (method == 'auto' and free_entry and request.ratio_free):
        return search.bound_answer(should_stop)
    return search.ga_answer(should_stop)


class _Planning:
    """One ``plan_turnaround`` run: the requested design evaluated, then its answer or a search."""

    def __init__(self, request, geometry, verify, verify_stop, on_generation, designs=None):
        self.request, self.geometry = request, geometry
        self.verify, self.verify_stop, self.on_generation = verify, verify_stop, on_generation
        self.evaluate = _Evaluations(request, geometry, designs)
        self.seeded = self.evaluate(request.requested)
        self.note = infeasibility(self.seeded)

    def verified(self, design):
        """Return ``_verified`` of ``design``: (collision_free, checked_window, verified)."""
        return verified(self.request.pitch, design, self.request.window, self.geometry,
                        self.verify, self.verify_stop, self.evaluate.designs)

    def design(self, best, history, run, **notes):
        """Return the TurnaroundDesign of ``best``; history: (best fitness, lengths, means)."""
        return _design(self.request, best, self.verified(best), self.evaluate, history, run,
                       **notes)

    def ratio_note(self, best, why):
        """Say why the requested ratios were not kept ('' when they were)."""
        if best.shape.radius_ratios == self.request.radius_ratios:
            return ''
        return 'radius_ratios %s were not kept: %s' % (
            ', '.join('%g' % k for k in self.request.radius_ratios), self.note or why)

    def requested_answer(self):
        """
        Return the requested design as the answer when it is proven optimal, else None.

        Proven: two arcs (the length ratio-free), the entry radius fixed and the design
        feasible over the fitness window and over the whole motion. A whole-motion check cut
        short by ``verify_stop`` answers it too (``verified`` False).
        """
        low, high = self.request.entry_bounds
        seeded = self.seeded
        if low != high or self.note or not self.request.ratio_free:
            return None
        free, checked, verified = self.verified(seeded)
        if verified and not free:
            self.note = ('benches touch on it after the fitness window (the whole motion was '
                         'checked)')
            return None
        if self.on_generation is not None:
            self.on_generation(0, seeded.length, seeded.fitness)
        return _design(self.request, seeded, (free, checked, verified), self.evaluate,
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

        lower, upper = request.genome_bounds
        result = minimize(lambda x: evaluate(x).fitness, lower, upper, request.config,
                          seed=request.seed, on_generation=report, should_stop=should_stop,
                          initial=np.array([request.requested]))
        best = evaluate(result.best)
        if len(best_lengths) < len(result.best_history):    # a generation cut short
            best_lengths.append(best.length)
        return self.design(best, (result.best_history, tuple(best_lengths),
                                  result.mean_history),
                           (result.generations, result.converged, result.stopped),
                           ratio_note=self.ratio_note(best, 'the GA found a better design'))

    def bound_answer(self, should_stop):
        """Return the shortest feasible two-arc design by the bound method (module docstring)."""
        search = BoundSearch(self)
        with stop_when(should_stop, 'should_stop') as scope:
            try:
                search.run()
            except Interrupted as error:
                if scope is None or error.scope is not scope:
                    raise
                search.stopped = True
        best = search.best if search.best is not None else self.seeded
        history = tuple(search.lengths) or (best.length,)
        fitness = tuple(search.fitness) or (best.fitness,)
        return self.design(best, (fitness, history, fitness),
                           (len(search.lengths), not search.stopped, search.stopped),
                           ratio_note=self.ratio_note(best, 'a shorter design needs another '
                                                      'ratio'),
                           method='bound', proven=search.proven)


def _design(request, best, verdict, evaluate, history, run, seed_optimal=False, ratio_note='',
            method='ga', proven=False):
    """Build the TurnaroundDesign of ``best`` (verdict: ``_verified``; run: GA flags)."""
    collision_free, checked, verified = verdict
    curve = turnaround_curve(request.pitch, best.shape)
    reference_length = s_curve_length(request.pitch, request.turnaround_radius)
    (best_fitness, best_lengths, mean_fitness), (generations, converged, stopped) = history, run
    return TurnaroundDesign(
        arcs=curve.arcs, curve=curve, shape=best.shape, total_length=float(curve.total_length),
        min_clearance=best.min_clearance, collision_free=bool(collision_free),
        checked_window=tuple(checked), best_fitness=tuple(best_fitness),
        best_length=tuple(best_lengths), mean_fitness=tuple(mean_fitness),
        generations=generations, evaluations=len(evaluate.cache), converged=bool(converged),
        stopped=bool(stopped), reference_length=reference_length,
        can_shorten=bool(collision_free and curve.total_length < reference_length - 1e-6),
        seed_optimal=bool(seed_optimal), ratio_note=ratio_note, verified=bool(verified),
        method=method, proven_optimal=bool(proven or seed_optimal))


def _verify_placements(request):
    """Placements of the whole-motion check of the requested design (a TurnaroundRequest)."""
    shape = TurnaroundShape(request.turnaround_radius, request.radius_ratios,
                            request.sweep_weights)
    window = (VERIFY_MARGIN_S + float(request.geometry.link_lengths().sum())
              + design_length(request.pitch, shape))
    return max(window, FITNESS_WINDOW[1] - FITNESS_WINDOW[0]) * VERIFY_PLACEMENTS_PER_S


def turnaround_estimate(request, budget):
    """
    Estimate what ``plan_turnaround`` costs for ``request``: its least answer, its memory.

    The GA answers its best design so far when its share of the time bound is up, so what must
    fit is the least answer: the requested design's evaluation (``DESIGN_PLACEMENTS``) and its
    check over the whole motion (``VERIFY_PLACEMENTS_PER_S`` per second of the motion
    window); memory ``DESIGN_BYTES`` and ``CACHE_ENTRY_BYTES`` per design the time bound lets
    it evaluate.

    >>> from dragon_kinematics.request_budget import Budget
    >>> budget = Budget(60.0, 2 ** 30, 1e6, 'request_timeout_s', 'request_memory_mb 1024')
    >>> turnaround_estimate(turnaround_request(), budget).what[-21:]  # 8 + 7 (8 - 2) designs
    'up to 50 designs kept'

    Parameters
    ----------
    request : turnaround_requests.TurnaroundRequest
        The checked request.
    budget : dragon_kinematics.request_budget.Budget
        Bounds how many designs the GA can evaluate, and so the memory its cache of results
        takes.

    Returns
    -------
    dragon_kinematics.request_budget.Estimate
        Its work in placements, its peak memory, and how to ask for less.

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
    Return the seconds (s) to keep for the whole-motion check after the GA: twice its estimate.

    Parameters
    ----------
    request : turnaround_requests.TurnaroundRequest
        The checked request.
    budget : dragon_kinematics.request_budget.Budget
        Its throughput converts the estimate to seconds.

    Returns
    -------
    float
        Seconds of the time bound the GA leaves to the check.

    """
    return 2.0 * budget.seconds_for(_verify_placements(request))
