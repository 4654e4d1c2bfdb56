"""
The dragon description: the benches and the scenario settings, one value per key of ``inputs``.

Every part of the system computes for one ``Dragon``: the nodes read it from their parameters
(the ``/**`` section of the shared dragon.yaml and any user file), ``dragon_answer`` and the main
job from the same files (``--params``, ``-p``). Each key is checked against its range in
``inputs.DRAGON``; ``validate`` adds what one key alone cannot say (the handle holes fit on a
bench, the turnaround S-curve fits in its circle). Units: m, m/s, rad.

>>> dragon = Dragon.from_values({'width': 0.36})
>>> dragon.geometry.width, dragon.is_contest(), dragon.differences()
(0.36, False, [('width', 0.36, 0.3)])
>>> Dragon().is_contest()
True
>>> Dragon.from_values({'n_benches': 2})
Traceback (most recent call last):
    ...
ValueError: n_benches must be in [3, 10000], got 2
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
    The benches (``geometry``) and the scenario settings; defaults are the contest's.

    coil_in_pitch, turnaround_pitch (m); head_speed (m/s); start_angle (rad, head front handle
    on the coil-in spiral at t = 0); turnaround_radius (m); radius_ratio (R1 / R2);
    speed_limit (m/s, problem 5).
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
        """
        Build and validate a dragon from ``{key: value}`` (keys of ``inputs.DRAGON``).

        Keys left out keep the contest's value. Raises ValueError for an unknown key, a value
        out of its range, or values that do not fit together (``validate``).
        """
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
        """
        Check every key's range and how the keys fit together; return self.

        Raises ValueError naming the key: a value out of its range, handle holes that leave no
        spacing on a bench, or an S-curve that does not fit in the turnaround circle.
        """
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
        """Return the coil-in ``Scenario`` (``pitch`` m, ``head_speed`` m/s: None = own)."""
        from .scenarios import coil_in
        return coil_in(pitch=pitch or self.coil_in_pitch,
                       head_speed=head_speed or self.head_speed, geometry=self.geometry,
                       theta0=self.start_angle)

    def turnaround(self, pitch=None, head_speed=None, shape=None):
        """
        Return the turnaround ``Scenario`` (``pitch`` m, ``head_speed`` m/s: None = own).

        ``shape``: a ``TurnaroundShape`` of its arcs (None: the dragon's, ``shape()``).
        """
        from .scenarios import turnaround
        return turnaround(pitch=pitch or self.turnaround_pitch,
                          head_speed=head_speed or self.head_speed, geometry=self.geometry,
                          shape=shape or self.shape())
