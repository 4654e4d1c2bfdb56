"""
The shortest two-arc turnaround without the GA: the bound method.

Two arcs' length L grows strictly with the entry radius r_e and does not depend on the ratio
(``turnaround_design``), so over entry_bounds [a, b] x ratio_bounds (1) any feasible design
with r_e = a is optimal, one evaluation proves it (tried at the requested ratio, then at
RATIO_GRID ratios across ratio_bounds); (2) otherwise the optimum is L(r*), r* the least
feasible entry radius over the ratios: at a fixed ratio feasibility is a threshold in r_e on
every scan we made (infeasible below, feasible above: the arcs only tighten as r_e falls), and
bisection finds it to ENTRY_TOLERANCE, a length within L' x 1e-5 m <= 4e-5 m. That part rests
on the threshold, over a range of ratios on their grid. Moving the tangent points inward
shortens the turn until the chain stops moving continuously, long before any contact: at
k = 2 below r_e = 4.2772 m, at k = 1 below ~2.9 m (about 8.6 m instead of 13.62 m).

Bisected from [4.0, 4.5] m to 0.1 m: three halvings (4.25 infeasible, 4.375 and 4.3125
feasible) leave a bracket 0.0625 m wide about that threshold (test_turnaround_bound.py checks
the verdicts on both sides of it):

>>> result = smallest_entry_radius(lower=4.0, upper=4.5, tolerance=0.1)
>>> result.lower, result.upper, result.evaluations
(4.25, 4.3125, 3)
"""

from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.interrupt import checkpoint
from dragon_kinematics.turnaround_shape import TurnaroundShape
import numpy as np

from .line_search import bisection
from .turnaround_design import FITNESS_WINDOW, infeasibility
from .turnaround_verdict import design_feasible

__all__ = ['smallest_entry_radius']

#: Entry-radius tolerance of the bisection (m), and how many ratios across ``ratio_bounds`` it
#: tries besides the requested one.
ENTRY_TOLERANCE = 1e-5
RATIO_GRID = 5


def smallest_entry_radius(pitch=contest.TURNAROUND_PITCH_M, radius_ratio=contest.RADIUS_RATIO,
                          lower=1.5, upper=contest.TURNAROUND_RADIUS_M, tolerance=1e-5,
                          window=FITNESS_WINDOW, geometry=BenchGeometry()):
    """
    Deterministic optimum of two arcs at a fixed ratio: bisection on feasibility in r_e (m).

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    radius_ratio : float
        R1 / R2 of the two arcs.
    lower, upper : float
        The entry-radius bracket (m), assumed infeasible below the threshold and feasible
        above (at ratio 2 the limit is the chain's continuity, r_e = 4.2772 m).
    tolerance : float
        Width (m) of the final bracket.
    window : tuple of float
        The time window (s at 1 m/s) a design is checked over
        (``turnaround_verdict.design_feasible``).
    geometry : BenchGeometry
        The benches.

    Returns
    -------
    dragon_planner.line_search.SearchResult
        The final bracket [lower, upper] of the least feasible entry radius; the length there
        is ``s_curve_length(pitch, result.upper)``.

    """
    return bisection(lambda r: design_feasible(pitch, TurnaroundShape(r, (radius_ratio,)),
                                               window, geometry), lower, upper, tolerance)


class BoundSearch:
    """
    The bound method's steps (module docstring) on a planning run: best, proven, history.

    Each design evaluated reports as a 'generation' (``on_generation``) with the best
    feasible length so far.
    """

    def __init__(self, planning):
        self.planning = planning
        self.best, self.proven, self.stopped = None, False, False
        self.lengths, self.fitness = [], []
        request = planning.request
        low, high = request.ratio_bounds
        grid = np.linspace(low, high, RATIO_GRID) if high > low else np.array([low])
        first = request.radius_ratios[0]
        self.ratios = [first] + [float(k) for k in grid if float(k) != first]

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
