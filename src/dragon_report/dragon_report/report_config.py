"""
What the report computes: ``ReportConfig`` (times, searches, GA, the dragon), no rclpy.

The numbers of the contest are the dragon's (``dragon_kinematics.dragon.Dragon``, from
``dragon_kinematics.contest``); the minimal-pitch search's bracket is the planner core's
default (``PlannerBracket``), read only when a pitch is searched, so a question that searches
none (``dragon_answer q1``) never loads the planner.  Units: m, s, m/s.
"""

from collections.abc import Sequence
from dataclasses import dataclass, field

from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import GA_GENERATIONS, GA_POPULATION, PITCH, PITCH_TOLERANCE
import numpy as np

__all__ = ['PlannerBracket', 'ReportConfig']


class PlannerBracket(Sequence):
    """
    The planner core's default pitch bracket (m): ``dragon_planner.pitch_search.DEFAULT_BRACKET``.

    A read-only pair (``lo, hi = bracket``, ``bracket[0]``) that imports the planner when it is
    first read, not when a ``ReportConfig`` is made.
    """

    def _values(self):
        from dragon_planner.pitch_search import DEFAULT_BRACKET
        return tuple(DEFAULT_BRACKET)

    def __getitem__(self, index):
        """Return the lower (0) or upper (1) end of the planner's bracket (m)."""
        return self._values()[index]

    def __len__(self):
        """Return 2: a bracket has two ends."""
        return len(self._values())

    def __eq__(self, other):
        """Compare as the pair of the planner's bracket."""
        if not isinstance(other, (tuple, PlannerBracket)):
            return NotImplemented
        return tuple(self) == tuple(other)

    def __hash__(self):
        """Hash as the pair."""
        return hash(tuple(self))

    def __repr__(self):
        """Name the bracket without importing the planner."""
        return 'PlannerBracket()'


@dataclass(frozen=True)
class ReportConfig:
    """
    What the report computes (s, m, m/s), for one ``dragon`` (the contest's by default).

    coil_in_times / turnaround_times: table times (integers, s); snapshot_times: dragon
    figures; sample_times: summary's sample rows; pitch_*: minimal-pitch search (bracket,
    by default the planner's: ``PlannerBracket``; tolerance; methods compared);
    radius_ratios: the two-arc S-curves' R1 / R2 whose lengths are compared; ga_*: the
    turnaround GA; paper_variants: also run the source paper's coarser checks as pitch searches
    (~30 s); turnaround_shape: a ``TurnaroundShape`` of the turnaround's arcs (None: the
    dragon's, ``Dragon.shape()``; read it as ``shape``). The dragon's keys (pitches, head speed,
    circle, ratio, speed limit, benches) are read through the properties below, so they exist
    once.
    """

    coil_in_times: tuple = tuple(float(t) for t in range(0, 301))
    turnaround_times: tuple = tuple(float(t) for t in range(-100, 101))
    snapshot_times: tuple = (0.0, 100.0, 200.0, 300.0)
    sample_times: tuple = (0.0, 60.0, 120.0, 180.0, 240.0, 300.0)
    turnaround_sample_times: tuple = (-100.0, -50.0, 0.0, 50.0, 100.0)
    pitch_bracket: Sequence = PlannerBracket()
    pitch_tolerance: float = 1e-6
    pitch_methods: tuple = ('illinois', 'improved_golden', 'golden', 'bisection')
    radius_ratios: tuple = (0.5, 1.0, 1.5, 2.0, 3.0)
    ga_population: int = GA_POPULATION.default
    ga_generations: int = GA_GENERATIONS.default
    ga_seed: int = 0
    dragon: Dragon = field(default_factory=Dragon)
    paper_variants: bool = True
    turnaround_shape: object = None

    coil_in_pitch = property(lambda self: self.dragon.coil_in_pitch)
    turnaround_pitch = property(lambda self: self.dragon.turnaround_pitch)
    head_speed = property(lambda self: self.dragon.head_speed)
    turnaround_radius = property(lambda self: self.dragon.turnaround_radius)
    radius_ratio = property(lambda self: self.dragon.radius_ratio)
    speed_limit = property(lambda self: self.dragon.speed_limit)
    geometry = property(lambda self: self.dragon.geometry)

    @property
    def shape(self):
        """Return the turnaround's ``TurnaroundShape``: the one given, else the dragon's."""
        return self.turnaround_shape or self.dragon.shape()

    def validate(self):
        """Raise ValueError for settings the report cannot run with; return self."""
        for name in ('coil_in_times', 'turnaround_times', 'snapshot_times', 'sample_times',
                     'turnaround_sample_times'):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.ndim != 1 or values.size < 1 or not np.all(np.isfinite(values)):
                raise ValueError(f'{name} must be a non-empty sequence of finite times')
        PITCH_TOLERANCE.check(self.pitch_tolerance, 'pitch_tolerance')
        if not isinstance(self.pitch_bracket, PlannerBracket):   # the planner checks its own
            lo, hi = self.pitch_bracket
            PITCH.check(lo, 'the lower end of pitch_bracket')
            PITCH.check(hi, 'the upper end of pitch_bracket')
            if not lo < hi:
                raise ValueError(
                    f'pitch_bracket must be lower < upper, got {self.pitch_bracket}')
        GA_POPULATION.check(self.ga_population, 'ga_population')
        GA_GENERATIONS.check(self.ga_generations, 'ga_generations')
        self.dragon.validate()
        return self

    @classmethod
    def quick(cls, dragon=None):
        """Return a reduced report (tests, --quick): few times, loose tolerances, a tiny GA."""
        return cls(coil_in_times=(0.0, 1.0, 60.0, 300.0), turnaround_times=(-100.0, 0.0, 100.0),
                   snapshot_times=(0.0, 300.0), sample_times=(0.0, 300.0),
                   turnaround_sample_times=(0.0,), pitch_tolerance=0.02,
                   radius_ratios=(1.0, 2.0), ga_population=4, ga_generations=2,
                   paper_variants=False, dragon=dragon or Dragon())
