"""
One turnaround design: its length, whether the chain moves through it, its least clearance.

A design is a ``dragon_kinematics.turnaround_shape.TurnaroundShape`` (the entry radius r_e, the
arcs' relative radii and sweeps) on a spiral of a given pitch; ``evaluate_design`` scores it.

Length. With gamma = atan(pitch / (2 pi r_e)) the spiral's pitch angle where the head leaves
it, two tangent arcs sweep pi - 2 gamma each and their radii sum to r_e / cos gamma, so

    L(r_e) = r_e (pi - 2 gamma) / cos gamma = sqrt(r_e^2 + u^2) (pi - 2 atan(u / r_e)),

u = pitch / (2 pi), whatever the ratio R1 / R2: a product of two positive, strictly increasing
functions of r_e, so L grows with r_e (13.621245 m for pitch 1.7, r_e = 4.5). Two arcs score
this closed form (exactly ratio-free, so no ratio can beat another by round-off); other shapes
(a third arc changes the length) their fitted arcs' length.

Fitness (m, minimised): L + lambda * penalty. Three things rule a design out. (1) Its arcs must
stay inside the turnaround circle (two tangent arcs always do). (2) The chain must move
continuously: the kinematics places each handle at the nearest chord root behind its
predecessor, and on tight arcs that root can vanish or a nearer one appear, so a handle leaps
along the path (``chain_jump``); penalty 1 m + the jump. (3) No two non-adjacent benches may
touch: penalty max(0, -c_min), c_min the least signed clearance over the fitness window
(``min_clearance_over``); 1 m when the chain cannot be placed at all. lambda (default 1000)
exceeds the largest |dL/dc| so a penalised optimum sits on the boundary. The fitness window,
by default from 10 s before the head enters the first arc to 60 s after, holds the head bench's
pass along the inner benches, where every contact and every jump of our scans happened; a plan
is then checked over the whole motion (``whole_motion_window``: until the tail has left the
arcs). Lengths m, times s at 1 m/s.
"""

from dataclasses import dataclass
import math
from typing import Optional

from dragon_collision.contact_search import min_clearance_over
from dragon_kinematics import contest
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError
from dragon_kinematics.repeats import repeat_time
from dragon_kinematics.scenarios import turnaround
from dragon_kinematics.turnaround_shape import default_sweeps, turnaround_curve
import numpy as np

__all__ = ['evaluate_design', 's_curve_length', 'ShapeRadii']

FITNESS_WINDOW = (-10.0, 60.0)
PENALTY_WEIGHT = 1000.0
#: Penalty (m of clearance) of a design whose chain cannot be placed on its arcs.
UNPLACEABLE_PENALTY = 1.0
#: Sampling step (s at 1 m/s) and tolerance (m) of the chain-continuity check.
JUMP_STEP = 0.05
JUMP_TOL = 0.02
#: How far (m) arcs may reach beyond the turnaround circle (round-off of the fit).
CIRCLE_TOL = 1e-9


def s_curve_length(pitch: float, entry_radius: float) -> float:
    """
    Return the closed-form length (m) of two tangent arcs entering at ``entry_radius`` (m).

    >>> round(s_curve_length(1.7, 4.5), 6)
    13.621245

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    entry_radius : float
        r_e (m), where the head leaves the spiral.

    Returns
    -------
    float
        L(r_e) = r_e (pi - 2 gamma) / cos gamma (m), gamma = atan(pitch / (2 pi r_e)).

    """
    pitch = positive('pitch', pitch)
    entry_radius = positive('entry_radius', entry_radius)
    gamma = math.atan(pitch / (2.0 * math.pi * entry_radius))
    return entry_radius * (math.pi - 2.0 * gamma) / math.cos(gamma)


def design_length(pitch: float, shape, curve=None) -> float:
    """
    Return the length (m) of ``shape``'s arcs: the closed form for the two-arc S-curve.

    ``curve``: its ``TurnaroundCurve`` if already fitted.
    """
    if shape.n_arcs == 2 and shape.sweeps == default_sweeps(2):
        return s_curve_length(pitch, shape.entry_radius)
    curve = turnaround_curve(pitch, shape) if curve is None else curve
    return float(curve.total_length)


def design_scenario(pitch, shape, geometry):
    """Return the turnaround ``Scenario`` of ``shape`` at 1 m/s."""
    return turnaround(pitch=pitch, head_speed=contest.HEAD_SPEED_M_S, geometry=geometry,
                      shape=shape)


def chain_jump(scenario, window: tuple, step: float = JUMP_STEP) -> tuple:
    """
    Largest discontinuity (m) of any handle's path position over ``window`` (s).

    On a grid of ``step`` the change of each handle's s must match step x its mean signed
    speed up to second order; returns (excess m, handle, time s) of the worst sample (e.g.
    pitch 1.7, entry radius 3 m, ratio 2: the head bench's rear handle jumps 3.6 m at
    t ~ 10.9 s). Every handle is sampled up to ``repeat_time``, then handles 0 to 2 only: a
    later handle's motion repeats an earlier one's (``dragon_kinematics.repeats``), jumps
    included. Raises ChainError when the chain cannot be placed.
    """
    times = np.arange(window[0], window[1] + 0.5 * step, step)
    split = int(np.searchsorted(times, repeat_time(scenario, times[0], times[-1])))
    n_all = scenario.geometry.n_benches
    worst = (-math.inf, 0, float(times[0]))
    for part, n_links in ((times[:split + 1], n_all), (times[split:], 2)):
        if part.size < 2:
            continue
        placed, signed = scenario.placement(part, n_links)
        excess = np.abs(np.diff(placed.s, axis=1)
                        - 0.5 * step * (signed[:, 1:] + signed[:, :-1]))
        k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        if excess[k, j] > worst[0]:
            worst = (float(excess[k, j]), int(k), float(part[j]))
    return worst


class ShapeRadii:
    """The entry radius and R1 / R2 of a result's ``shape`` (a ``TurnaroundShape``)."""

    @property
    def entry_radius(self) -> float:
        """Return the entry radius (m)."""
        return self.shape.entry_radius

    @property
    def radius_ratio(self) -> float:
        """Return R1 / R2 (the two-arc S-curve's ratio; the first two arcs' otherwise)."""
        return self.shape.radii[0] / self.shape.radii[1]


@dataclass(frozen=True)
class DesignEvaluation(ShapeRadii):
    """
    One design and its fitness.

    shape (``TurnaroundShape``); length (m); min_clearance (m, least clearance over the
    window; -inf when unplaceable, NaN when not computed); penalty (m); fitness (m);
    placeable; max_jump (m, the ``chain_jump`` excess; inf when unplaceable) and continuous
    (max_jump <= JUMP_TOL); clearance_proven: the least clearance's certified lower bound is
    positive (no contact in the window: the whole-motion check skips it); outside (m): how far
    the arcs reach beyond the turnaround circle (0 inside).
    """

    shape: object
    length: float
    min_clearance: float
    penalty: float
    fitness: float
    placeable: bool
    max_jump: float = 0.0
    continuous: bool = True
    clearance_proven: bool = False
    outside: float = 0.0


def evaluate_design(pitch: float, shape, window: tuple = FITNESS_WINDOW,
                    penalty_weight: float = PENALTY_WEIGHT,
                    geometry: BenchGeometry = BenchGeometry(), tol: float = 1e-4,
                    circle: Optional[float] = None) -> DesignEvaluation:
    """
    Score one design: its length, penalties and fitness (module docstring).

    The contest design scores its length, r (pi - 2 gamma) / cos gamma, unpenalised: its
    chain moves continuously and no two benches touch.

    >>> from dragon_kinematics.turnaround_shape import TurnaroundShape
    >>> design = evaluate_design(1.7, TurnaroundShape(4.5, (2.0,)))
    >>> gamma = math.atan(1.7 / (2.0 * math.pi * 4.5))
    >>> round(design.fitness, 9), round(4.5 * (math.pi - 2.0 * gamma) / math.cos(gamma), 9)
    (13.621244907, 13.621244907)
    >>> design.penalty, design.continuous, design.min_clearance > 0.0
    (0.0, True, True)

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    shape : dragon_kinematics.turnaround_shape.TurnaroundShape
        The design.
    window : tuple of float
        The fitness window (t_start, t_end), s at 1 m/s (t = 0: the head enters the arcs).
    penalty_weight : float
        lambda of the fitness L + lambda * penalty.
    geometry : BenchGeometry
        The benches.
    tol : float
        Accuracy (m) of the least clearance.
    circle : float, optional
        Radius (m) of the turnaround circle the arcs must stay in (default: the entry radius).

    Returns
    -------
    DesignEvaluation
        shape, length (m), min_clearance (m; -inf when unplaceable, NaN when not computed),
        penalty (m), fitness (m), placeable, max_jump (m) and continuous, clearance_proven,
        outside (m beyond the circle).

    Raises
    ------
    ValueError
        Arcs that do not fit.

    """
    scenario = design_scenario(pitch, shape, geometry)
    outside = max(scenario.turnaround.farthest()
                  - (shape.entry_radius if circle is None else circle), 0.0)
    length = design_length(pitch, shape, scenario.turnaround)
    if outside > CIRCLE_TOL:
        penalty = UNPLACEABLE_PENALTY + outside
        return DesignEvaluation(shape, length, math.nan, penalty,
                                length + penalty_weight * penalty, True, outside=outside)
    jump, proven = math.inf, False
    try:
        jump = chain_jump(scenario, window)[0]
        if jump > JUMP_TOL:
            c_min, penalty, placeable = math.nan, UNPLACEABLE_PENALTY + jump, True
        else:
            least = min_clearance_over(scenario, window[0], window[1], tol=tol)
            c_min, proven = float(least.value), bool(least.lower_bound > 0.0)
            penalty, placeable = max(0.0, -c_min), True
    except ChainError:
        c_min, penalty, placeable = -math.inf, UNPLACEABLE_PENALTY, False
    return DesignEvaluation(shape, length, c_min, penalty, length + penalty_weight * penalty,
                            placeable, jump, bool(jump <= JUMP_TOL), proven)


def infeasibility(design: DesignEvaluation) -> str:
    """Why a design is ruled out over the fitness window ('' when it is not), in words."""
    if design.outside > CIRCLE_TOL:
        return 'its arcs leave the turnaround circle by %.3g m' % design.outside
    if not design.placeable:
        return 'the chain cannot be placed on its arcs'
    if not design.continuous:
        return ('the chain does not move continuously on it: a handle leaps %.3g m along the '
                'path (more than %g m)' % (design.max_jump, JUMP_TOL))
    if design.penalty > 0.0:
        return 'two benches touch on it (least clearance %.3g m)' % design.min_clearance
    return ''
