"""
The turnaround's shape: tangent circular arcs from the coil-in spiral to the coil-out spiral.

Lengths m, angles rad. Design notes: docs/kinematics.md#turnaround_shape
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import contest, spiral
from .arguments import positive
from .roots import bracketed_root

__all__ = ['default_sweeps', 'TurnaroundShape', 'turnaround_curve']

#: Samples of the sweep scale mu over (0, 2 pi / max |w|) that bracket the fit's first root.
_MU_SAMPLES = 4096


@dataclass(frozen=True, eq=False)
class Arc:
    """Circular arc (m, rad): center (2,), radius, start_angle, signed sweep_angle, length."""

    center: np.ndarray
    radius: float
    start_angle: float
    sweep_angle: float
    length: float

    def point(self, u) -> np.ndarray:
        """Point (m) at arc length u (m) from the start, shape u.shape + (2,)."""
        u = np.asarray(u, dtype=float)
        a = self.start_angle + math.copysign(1.0, self.sweep_angle) * u / self.radius
        return np.stack((self.center[0] + self.radius * np.cos(a),
                         self.center[1] + self.radius * np.sin(a)), axis=-1)

    def farthest(self) -> float:
        """Return the largest distance (m) of a point of the arc from the origin."""
        ends = np.hypot(*self.point(np.array([0.0, self.length])).T).max()
        away = math.atan2(self.center[1], self.center[0])      # farthest direction
        turns = math.copysign(1.0, self.sweep_angle) * (away - self.start_angle)
        if turns % (2.0 * math.pi) <= abs(self.sweep_angle):
            return float(math.hypot(*self.center) + self.radius)
        return float(ends)


def default_sweeps(n_arcs):
    """
    Return the default sweep weights of n arcs: the first n - 1 share a clockwise turn.

    Parameters
    ----------
    n_arcs : int
        At least 2.

    Returns
    -------
    tuple of float
        -1 / (n - 1) each, then 1.

    """
    return tuple([-1.0 / (n_arcs - 1)] * (n_arcs - 1) + [1.0])


@dataclass(frozen=True)
class TurnaroundShape:
    """
    A turnaround design: where the arcs start, their relative radii and signed sweeps.

    Parameters
    ----------
    entry_radius : float
        Radius (m) of the circle where the head leaves the coil-in spiral.
    radius_ratios : tuple of float
        R_i / R_n (> 0) of the first n - 1 of n >= 2 arcs.
    sweep_weights : tuple of float
        n signed weights summing to 0, negative clockwise (empty: ``default_sweeps``).

    Raises
    ------
    ValueError
        Values that cannot describe arcs.

    """

    entry_radius: float = contest.TURNAROUND_RADIUS_M
    radius_ratios: tuple = (contest.RADIUS_RATIO,)
    sweep_weights: tuple = field(default=())

    def __post_init__(self):
        positive('entry_radius', self.entry_radius)
        ratios = tuple(positive('radius_ratios[%d]' % i, k)
                       for i, k in enumerate(self.radius_ratios))
        if not ratios:
            raise ValueError('a turnaround needs at least two arcs (one radius ratio)')
        weights = tuple(float(w) for w in self.sweep_weights) or default_sweeps(len(ratios) + 1)
        if len(weights) != len(ratios) + 1:
            raise ValueError('sweep_weights needs one weight per arc (%d), got %d'
                             % (len(ratios) + 1, len(weights)))
        if not all(math.isfinite(w) and w != 0.0 for w in weights):
            raise ValueError('sweep_weights must be finite and non-zero, got %r' % (weights,))
        total = math.fsum(weights)
        if abs(total) > 1e-12 * max(abs(w) for w in weights):
            raise ValueError('sweep_weights must sum to 0 (the turn ends heading as it began), '
                             'got sum %g' % total)
        object.__setattr__(self, 'radius_ratios', ratios)
        object.__setattr__(self, 'sweep_weights', weights)

    @property
    def n_arcs(self) -> int:
        """Return the number of arcs."""
        return len(self.radius_ratios) + 1

    @property
    def radii(self) -> tuple:
        """Return the arcs' radii relative to the last one, (n,)."""
        return self.radius_ratios + (1.0,)

    @property
    def sweeps(self) -> tuple:
        """Return the sweep weights, (n,)."""
        return self.sweep_weights


@dataclass(frozen=True, eq=False)
class TurnaroundCurve:
    """
    A fitted turnaround (m, rad): its ``arcs`` (``Arc``) from A to B, tangent at every joint.

    Also shape, entry_theta = exit_theta (= entry_radius / b), entry_point A, exit_point B = -A
    and total_length: the arcs' lengths summed.
    """

    arcs: tuple
    shape: TurnaroundShape
    entry_theta: float
    exit_theta: float
    entry_point: np.ndarray
    exit_point: np.ndarray
    total_length: float

    def farthest(self) -> float:
        """Return the largest distance (m) of a point of the arcs from the spiral centre."""
        return max(arc.farthest() for arc in self.arcs)


def _chords(mu, radii, weights, heading):
    """Return V(mu) (..., 2) for mu of any shape: the arcs' chords at unit scale."""
    mu = np.asarray(mu, dtype=float)[..., None]
    w = np.asarray(weights)
    sweeps = mu * w
    headings = heading + mu * np.concatenate(([0.0], np.cumsum(w)[:-1])) + 0.5 * sweeps
    size = np.asarray(radii) * 2.0 * np.sin(0.5 * np.abs(sweeps))
    return np.stack(((size * np.cos(headings)).sum(axis=-1),
                     (size * np.sin(headings)).sum(axis=-1)), axis=-1)


def _sweep_scale(a, heading, shape):
    """Return the first mu > 0 with V(mu) parallel to -A (docs/kinematics.md); ValueError."""
    radii, weights = shape.radii, shape.sweeps

    def cross(mu):
        v = _chords(mu, radii, weights, heading)
        return v[..., 0] * a[1] - v[..., 1] * a[0]
    top = 2.0 * math.pi / max(abs(w) for w in weights)
    grid = np.linspace(0.0, top, _MU_SAMPLES + 1)[1:]
    values = cross(grid)
    ahead = _chords(grid, radii, weights, heading) @ a < 0.0
    change = np.flatnonzero((values[:-1] * values[1:] <= 0.0) & (ahead[:-1] | ahead[1:]))
    for i in change:
        lo, hi = float(grid[i]), float(grid[i + 1])
        mu = lo if values[i] == 0.0 else hi if values[i + 1] == 0.0 else bracketed_root(
            lambda x: float(cross(x)), lo, hi, xtol=1e-15, rtol=4e-16)
        if float(_chords(mu, radii, weights, heading) @ a) < 0.0:
            return mu
    raise ValueError('the arcs do not fit: no tangent chain of arcs of radii %s and sweeps %s '
                     'joins the spirals' % (radii, weights))


def turnaround_curve(pitch: float = contest.TURNAROUND_PITCH_M,
                     shape: TurnaroundShape = TurnaroundShape()) -> TurnaroundCurve:
    """
    Fit the arcs of ``shape`` between the spirals of ``pitch`` (m): a ``TurnaroundCurve``.

    The contest's S-curve (circle r = 4.5 m) is r (pi - 2 gamma) / cos gamma long, gamma the
    spiral's pitch angle there:

    >>> curve, gamma = turnaround_curve(1.7), math.atan(1.7 / (2.0 * math.pi * 4.5))
    >>> round(curve.total_length, 9), round(4.5 * (math.pi - 2.0 * gamma) / math.cos(gamma), 9)
    (13.621244907, 13.621244907)

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    shape : TurnaroundShape
        The design.

    Returns
    -------
    TurnaroundCurve
        The arcs from A to B, tangent at every joint.

    Raises
    ------
    ValueError
        A pitch that is not finite and positive, or arcs that do not fit.

    """
    b = spiral.spiral_b(pitch)
    r = shape.entry_radius
    theta = r / b
    a = r * np.array([math.cos(theta), math.sin(theta)])
    t = -spiral.tangent(theta)                      # coil-in direction of motion at A
    heading = math.atan2(t[1], t[0])
    mu = _sweep_scale(a, heading, shape)
    scale = 2.0 * r / float(np.hypot(*_chords(mu, shape.radii, shape.sweeps, heading)))
    arcs, point = [], a
    for k, w in zip(shape.radii, shape.sweeps):
        radius, sweep = scale * k, mu * w
        side = math.copysign(1.0, sweep)            # centre on the left for a left turn
        centre = point + radius * side * np.array([-math.sin(heading), math.cos(heading)])
        start = math.atan2(point[1] - centre[1], point[0] - centre[0])
        arcs.append(Arc(center=centre, radius=radius, start_angle=start, sweep_angle=sweep,
                        length=radius * abs(sweep)))
        point = centre + radius * np.array([math.cos(start + sweep), math.sin(start + sweep)])
        heading += sweep
    return TurnaroundCurve(arcs=tuple(arcs), shape=shape, entry_theta=theta, exit_theta=theta,
                           entry_point=a, exit_point=-a,
                           total_length=math.fsum(arc.length for arc in arcs))
