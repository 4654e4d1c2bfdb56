"""
The turnaround's shape: tangent circular arcs from the coil-in spiral to the coil-out spiral.

The head leaves the coil-in spiral r = b theta (b = pitch / (2 pi)) at the point A where it
crosses the circle r = entry_radius and rejoins the coil-out spiral (the point reflection of
the coil-in one) at B = -A. Because of the reflection the direction of motion T is the same at
A and B, so any chain of tangent arcs from (A, T) to (B, T) whose signed sweeps sum to zero
joins both spirals smoothly.

A ``TurnaroundShape`` is the design: the entry radius, the arcs' radii relative to the last
(``radius_ratios``: R_i / R_n for the first n - 1 of n arcs) and their signed sweeps relative
to one another (``sweep_weights``, summing to 0, negative clockwise: the coil-in's own turn; by
default the first n - 1 arcs share a clockwise turn equally and the last undoes it, which for
two arcs is the contest's S-curve). ``turnaround_curve`` fits it: with radii lambda k_i and
sweeps mu w_i, the end point is A + lambda V(mu) where V sums the arcs' unit-radius chords, so
mu is the first root of V(mu) x A = 0 with V . A < 0 (V parallel to B - A = -2A), and
lambda = 2 |A| / |V(mu)|.

Two arcs have a closed form (checked in the tests): with gamma = atan(pitch / (2 pi r_e)) the
spiral's pitch angle at A, R1 + R2 = r_e / cos gamma and both arcs sweep pi - 2 gamma, so the
length r_e (pi - 2 gamma) / cos gamma does not depend on the ratio R1 / R2; a third arc
changes that. Lengths m, angles rad.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import contest, spiral
from .arguments import positive
from .roots import bracketed_root

__all__ = ['Arc', 'default_sweeps', 'TurnaroundCurve', 'TurnaroundShape', 'turnaround_curve']

#: Samples of the sweep scale mu over (0, 2 pi / max |w|) that bracket the fit's first root.
_MU_SAMPLES = 4096


@dataclass(frozen=True, eq=False)
class Arc:
    """
    Circular arc (m, rad).

    center (2,), radius, start_angle (polar angle of the arc's start point about its centre),
    sweep_angle (signed, + = counter-clockwise) and length = radius * |sweep_angle|.

    A quarter circle of radius 2 m about the origin, counter-clockwise from (2, 0): half way
    along it is at 2 (cos 45 deg, sin 45 deg) = (sqrt 2, sqrt 2).

    >>> arc = Arc(center=np.zeros(2), radius=2.0, start_angle=0.0, sweep_angle=math.pi / 2.0,
    ...           length=math.pi)
    >>> arc.point([0.0, math.pi / 2.0, math.pi]).round(12) + 0.0
    array([[2.        , 0.        ],
           [1.41421356, 1.41421356],
           [0.        , 2.        ]])
    """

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

    >>> default_sweeps(2), default_sweeps(3)
    ((-1.0, 1.0), (-0.5, -0.5, 1.0))
    """
    return tuple([-1.0 / (n_arcs - 1)] * (n_arcs - 1) + [1.0])


@dataclass(frozen=True)
class TurnaroundShape:
    """
    A turnaround design: ``entry_radius`` (m) and the arcs, relative radii and sweeps.

    ``radius_ratios``: R_i / R_n of the first n - 1 arcs (n >= 2), each > 0;
    ``sweep_weights``: n signed weights summing to 0 (empty: ``default_sweeps``). Raises
    ValueError for values that cannot describe arcs.

    >>> shape = TurnaroundShape(4.5)                # the contest's: R1 = 2 R2
    >>> shape.n_arcs, shape.radii, shape.sweeps
    (2, (2.0, 1.0), (-1.0, 1.0))
    >>> TurnaroundShape(4.5, (1.0, 2.0), (-1.0, 1.0, 1.0))
    Traceback (most recent call last):
        ...
    ValueError: sweep_weights must sum to 0 (the turn ends heading as it began), got sum 1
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

    shape: the ``TurnaroundShape``; entry_theta / exit_theta: theta on the coil-in / coil-out
    spiral at A / B (equal, = entry_radius / b); entry_point A (2,), exit_point B = -A (2,);
    total_length: the arcs' lengths summed.

    The contest's turnaround (pitch 1.7 m, circle 4.5 m, R1 = 2 R2): the radii sum to
    r / cos gamma and the length is r (pi - 2 gamma) / cos gamma (module docstring):

    >>> curve = turnaround_curve(1.7)
    >>> gamma = math.atan(1.7 / (2.0 * math.pi * 4.5))
    >>> round(curve.total_length, 9), round(4.5 * (math.pi - 2.0 * gamma) / math.cos(gamma), 9)
    (13.621244907, 13.621244907)
    >>> round(sum(arc.radius for arc in curve.arcs), 9), round(4.5 / math.cos(gamma), 9)
    (4.508126502, 4.508126502)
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
    """Return the first mu > 0 with V(mu) parallel to -A (module docstring); ValueError."""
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

    Parameters
    ----------
    pitch : float
        Spiral pitch (m).
    shape : TurnaroundShape
        Entry radius (m), relative radii and sweeps of the arcs.

    Returns
    -------
    TurnaroundCurve
        The arcs from A to B, tangent at every joint.

    Raises
    ------
    ValueError
        A pitch that is not finite and positive, or arcs that do not fit.

    Examples
    --------
    The contest's S-curve with its first arc split in two equal halves is the same curve:

    >>> two = turnaround_curve(1.7, TurnaroundShape(4.5, (2.0,)))
    >>> three = turnaround_curve(1.7, TurnaroundShape(4.5, (2.0, 2.0)))
    >>> round(three.total_length, 9) == round(two.total_length, 9), len(three.arcs)
    (True, 3)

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
