"""
The dragon description: the benches and the scenario settings, one value per key of ``inputs``.

Units: m, m/s, rad. Design notes: docs/kinematics.md#dragon
"""

from dataclasses import dataclass, field, fields

from .bench import BenchGeometry
from .inputs import DRAGON, DRAGON_BY_NAME, GEOMETRY_KEYS

__all__ = ['Dragon']


def _default(name):
    return field(default=DRAGON_BY_NAME[name].default)


@dataclass(frozen=True)
class Dragon:
    """
    The benches and the scenario settings; defaults are the contest's.

    >>> Dragon.from_values({'width': 0.36}).differences()
    [('width', 0.36, 0.3)]

    Parameters
    ----------
    geometry : BenchGeometry
        The benches.
    coil_in_pitch, turnaround_pitch, head_speed, start_angle : float
        m, m, m/s, rad: each as its ``inputs.DRAGON`` quantity describes it.
    turnaround_radius, radius_ratio, speed_limit : float
        m, R1 / R2, m/s: likewise.

    """

    geometry: BenchGeometry = field(default_factory=BenchGeometry)
    coil_in_pitch: float = _default('coil_in_pitch')
    turnaround_pitch: float = _default('turnaround_pitch')
    head_speed: float = _default('head_speed')
    start_angle: float = _default('start_angle')
    turnaround_radius: float = _default('turnaround_radius')
    radius_ratio: float = _default('radius_ratio')
    speed_limit: float = _default('speed_limit')

    @classmethod
    def from_values(cls, values):
        """Build and validate a dragon from ``{key: value}`` (ValueError); omitted: contest's."""
        unknown = sorted(set(values) - set(DRAGON_BY_NAME))
        if unknown:
            raise ValueError('unknown dragon key %s (the keys: %s)' % (
                ', '.join(unknown), ', '.join(q.name for q in DRAGON)))
        checked = {name: DRAGON_BY_NAME[name].check(value) for name, value in values.items()}
        geometry = BenchGeometry(**{k: checked.pop(k) for k in GEOMETRY_KEYS if k in checked})
        return cls(geometry=geometry, **checked).validate()

    def values(self):
        """Return ``{key: value}`` of every key, in the order of ``inputs.DRAGON``."""
        own = {f.name: getattr(self, f.name) for f in fields(self) if f.name != 'geometry'}
        own.update({k: getattr(self.geometry, k) for k in GEOMETRY_KEYS})
        return {q.name: own[q.name] for q in DRAGON}

    def differences(self):
        """Return ``[(key, value, contest value)]`` for every key that is not the contest's."""
        return [(q.name, value, q.default) for q, value in zip(DRAGON, self.values().values())
                if value != q.default]

    def is_contest(self):
        """Whether every key has the contest's value."""
        return not self.differences()

    def validate(self):
        """Check every key's range and how the keys fit together (ValueError); return self."""
        for name, value in self.values().items():
            DRAGON_BY_NAME[name].check(value)
        self.geometry.validate()
        from .turnaround_shape import turnaround_curve
        # the S-curve must exist for this pitch and circle
        turnaround_curve(self.turnaround_pitch, self.shape())
        return self

    def shape(self):
        """Return the dragon's ``TurnaroundShape``: two arcs entering at its circle."""
        from .turnaround_shape import TurnaroundShape
        return TurnaroundShape(self.turnaround_radius, (self.radius_ratio,))

    def coil_in(self, pitch=None, head_speed=None):
        """Return the coil-in ``Scenario`` (``pitch`` m, ``head_speed`` m/s; None: own)."""
        from .scenarios import coil_in
        return coil_in(pitch=pitch or self.coil_in_pitch,
                       head_speed=head_speed or self.head_speed, geometry=self.geometry,
                       theta0=self.start_angle)

    def turnaround(self, pitch=None, head_speed=None, shape=None):
        """Return the turnaround ``Scenario`` (None: own pitch, head speed, ``shape()``)."""
        from .scenarios import turnaround
        return turnaround(pitch=pitch or self.turnaround_pitch,
                          head_speed=head_speed or self.head_speed, geometry=self.geometry,
                          shape=shape or self.shape())
