"""
What a turnaround request asks of ``turnaround_search.plan_turnaround``: its fields checked.

``turnaround_args`` reads a PlanTurnaround request or GA goal (any object with its fields): a
field left at zero (or empty) means the graph's dragon's value (``dragon_kinematics.dragon``),
any other value must lie in its range of ``dragon_kinematics.inputs``. ``turnaround_request``
checks the search's own arguments (bounds, fitness window, GA settings). Both return a frozen
``TurnaroundRequest`` or raise ValueError naming the field and the rule. No rclpy here; the
other services' requests are checked in ``planner_requests``.
"""

from dataclasses import dataclass
import math
import numbers

from dragon_kinematics import contest
from dragon_kinematics.arguments import positive
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.inputs import GA_GENERATIONS, GA_POPULATION, RADIUS_RATIO
from dragon_kinematics.inputs import TURNAROUND_PITCH, TURNAROUND_RADIUS
from dragon_kinematics.turnaround_shape import default_sweeps, TurnaroundShape

from .genetic import GAConfig
from .turnaround_design import FITNESS_WINDOW, PENALTY_WEIGHT

__all__ = ['turnaround_args', 'TurnaroundRequest', 'MAX_GENERATIONS', 'MAX_POPULATION']

MAX_POPULATION = GA_POPULATION.high
MAX_GENERATIONS = GA_GENERATIONS.high
#: The GA's default range of each radius ratio, widened to hold the requested ones.
DEFAULT_RATIO_BOUNDS = (1.0, 3.0)


def turnaround_args(request, dragon, population, generations):
    """
    Return the ``TurnaroundRequest`` of a PlanTurnaround request or GA goal.

    The shape is ``radius_ratios`` when given, else two arcs of R1 / R2 = ``radius_ratio``;
    both left empty (0), it is the dragon's own (``Dragon.shape()``), whatever its number of
    arcs.

    Parameters
    ----------
    request
        The request or goal: its fields (0: the dragon's value).
    dragon : dragon_kinematics.dragon.Dragon
        The graph's dragon.
    population, generations : int
        The node's defaults for the fields left at 0.

    Returns
    -------
    TurnaroundRequest

    Raises
    ------
    ValueError
        A field out of its range, named.

    """
    ratios, weights = _requested_arcs(request, dragon.shape())
    return turnaround_request(
        pitch=TURNAROUND_PITCH.or_default(request.pitch, dragon.turnaround_pitch,
                                          label='pitch'),
        turnaround_radius=TURNAROUND_RADIUS.or_default(
            request.turnaround_radius, dragon.turnaround_radius, label='turnaround_radius'),
        radius_ratios=ratios, sweep_weights=weights,
        population=GA_POPULATION.or_default(request.population, population, label='population'),
        generations=GA_GENERATIONS.or_default(request.generations, generations,
                                              label='generations'),
        seed=int(request.seed), geometry=dragon.geometry)


def _requested_arcs(request, own):
    """
    Return the request's (radius_ratios, sweep_weights); fields left empty: the shape ``own``.

    ``radius_ratio`` (R1 / R2) is checked whether or not ``radius_ratios`` is given; its 0
    means R1 / R2 of ``own``, and then ``own``'s ratios and (unless given) its sweeps.
    """
    first = own.radii[0] / own.radii[1]
    ratio = RADIUS_RATIO.or_default(request.radius_ratio, first, label='radius_ratio')
    weights = tuple(request.sweep_weights)
    if len(request.radius_ratios):
        return tuple(RADIUS_RATIO.check(k, 'radius_ratios[%d]' % i)
                     for i, k in enumerate(request.radius_ratios)), weights
    if request.radius_ratio:
        return (ratio,), weights
    return own.radius_ratios, weights or own.sweep_weights


@dataclass(frozen=True)
class TurnaroundRequest:
    """
    A checked ``plan_turnaround`` request: floats, (low, high) bounds, the GA settings.

    Made by ``turnaround_request`` (which checks them) or ``turnaround_args``.

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    turnaround_radius : float
        Radius (m) of the turnaround circle.
    radius_ratios, sweep_weights : tuple
        The requested shape's arcs (``TurnaroundShape``).
    entry_bounds : tuple
        (low, high) of the entry radius (m): the search box.
    ratio_bounds : tuple
        (low, high) of every radius ratio: the search box.
    penalty_weight : float
        Weight of a design's infeasibility in its fitness.
    window : tuple
        (start, end) of the fitness window (s).
    seed : int
        The GA's random seed.
    config : GAConfig
        The GA's settings.
    geometry : BenchGeometry
        The benches.

    """

    pitch: float
    turnaround_radius: float
    radius_ratios: tuple
    sweep_weights: tuple
    entry_bounds: tuple
    ratio_bounds: tuple
    penalty_weight: float
    window: tuple
    seed: int
    config: GAConfig
    geometry: BenchGeometry

    @property
    def requested(self):
        """Return the requested design's genome: (upper entry bound m, ratios...)."""
        return (self.entry_bounds[1],) + self.radius_ratios

    @property
    def ratio_free(self):
        """Whether every design has the closed-form length: two arcs, the default sweeps."""
        return len(self.radius_ratios) == 1 and self.sweep_weights == default_sweeps(2)

    @property
    def genome_bounds(self):
        """Return (lower, upper) of the GA's genome: entry radius, then each ratio."""
        n = len(self.radius_ratios)
        return ([self.entry_bounds[0]] + [self.ratio_bounds[0]] * n,
                [self.entry_bounds[1]] + [self.ratio_bounds[1]] * n)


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


def _window(window):
    try:
        t0, t1 = (float(x) for x in window)
    except (TypeError, ValueError):
        raise ValueError(f'window must be a pair of times, got {window!r}') from None
    if not (math.isfinite(t0) and math.isfinite(t1)) or not t0 < t1:
        raise ValueError(f'window must be finite with start < end, got {window!r}')
    return t0, t1


def _ratio_range(ratios, ratio_bounds):
    """Return the GA's range of every ratio, which always holds the requested ones."""
    if ratio_bounds is None:
        return (min(DEFAULT_RATIO_BOUNDS[0], *ratios), max(DEFAULT_RATIO_BOUNDS[1], *ratios))
    low, high = _bounds('ratio_bounds', ratio_bounds)
    if not all(low <= k <= high for k in ratios):
        raise ValueError(f'radius_ratios {ratios!r} lie outside ratio_bounds [{low!r}, '
                         f'{high!r}]: the requested design must be one the GA can keep')
    return low, high


def turnaround_request(pitch=contest.TURNAROUND_PITCH_M,
                       turnaround_radius=contest.TURNAROUND_RADIUS_M,
                       radius_ratio=contest.RADIUS_RATIO, radius_ratios=None, sweep_weights=(),
                       population=8, generations=8, seed=0, entry_bounds=None,
                       ratio_bounds=None, penalty_weight=PENALTY_WEIGHT, window=FITNESS_WINDOW,
                       config=None, geometry=BenchGeometry()):
    """
    Check ``plan_turnaround``'s arguments: a ``TurnaroundRequest`` (ValueError naming the first).

    ``radius_ratios`` (R_i / R_n of n arcs) default to (``radius_ratio``,): two arcs;
    ``entry_bounds`` to (R, R): the tangent points on the circle; ``ratio_bounds`` to
    DEFAULT_RATIO_BOUNDS widened to the requested ratios.

    >>> turnaround_request(radius_ratios=(2.0, 3.0)).genome_bounds
    ([4.5, 1.0, 1.0], [4.5, 3.0, 3.0])
    >>> turnaround_request(radius_ratio=2.0, ratio_bounds=(2.5, 3.0))
    Traceback (most recent call last):
        ...
    ValueError: radius_ratios (2.0,) lie outside ratio_bounds [2.5, 3.0]: the requested \
design must be one the GA can keep
    """
    pitch = positive('pitch', pitch)
    turnaround_radius = positive('turnaround_radius', turnaround_radius)
    ratios = (radius_ratio,) if radius_ratios is None else tuple(radius_ratios)
    shape = TurnaroundShape(turnaround_radius, ratios, tuple(sweep_weights))
    if entry_bounds is None:
        entry_bounds = (turnaround_radius, turnaround_radius)
    entry_bounds = _bounds('entry_bounds', entry_bounds, turnaround_radius)
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f'seed must be a non-negative integer, got {seed!r}')
    if config is None:
        config = GAConfig.for_population(population, generations, patience=3)
    config.validate()
    return TurnaroundRequest(pitch, turnaround_radius, shape.radius_ratios, shape.sweep_weights,
                             entry_bounds, _ratio_range(shape.radius_ratios, ratio_bounds),
                             positive('penalty_weight', penalty_weight), _window(window),
                             int(seed), config, geometry.validate())
