"""
The pieces of a path: coil-in and coil-out pieces of the spiral, circular arcs and lines.

A coil-in piece of r = b * theta is traversed with theta decreasing (clockwise, inward), a
coil-out piece (the point reflection of the coil-in spiral through the origin) outward with
theta increasing (counter-clockwise). Every piece has a local arc length u in [u_min, u_max]
and a native parameter p (theta in rad on spirals, u in m on arcs) in which points are cheap;
``paths.PiecewisePath`` places pieces end to end. Curvature is signed: > 0 when the path turns
left (counter-clockwise). Lengths m, angles rad.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import spiral

SEGMENT_COIL_IN = 0
SEGMENT_ARC1 = 1
SEGMENT_ARC2 = 2
SEGMENT_COIL_OUT = 3

__all__ = ['ArcPiece', 'CoilInSpiral', 'CoilOutSpiral', 'LinePiece', 'SEGMENT_ARC1',
           'SEGMENT_ARC2', 'SEGMENT_COIL_IN', 'SEGMENT_COIL_OUT']


@dataclass(frozen=True)
class _SpiralPiece:
    """Shared code of the two spiral pieces; ``mirror`` = +1 (coil-in) or -1 (coil-out)."""

    pitch: float
    theta_start: float
    theta_end: float

    def __post_init__(self):
        spiral.spiral_b(self.pitch)
        for name in ('theta_start', 'theta_end'):
            value = getattr(self, name)
            if math.isnan(value) or value < 0.0:
                raise ValueError(f'{name} must be >= 0, got {value!r}')

    @property
    def b(self) -> float:
        return self.pitch / (2.0 * math.pi)

    def point(self, p):
        return self.mirror * spiral.point(p, self.b)

    def _arc(self, theta):
        """Spiral arc length (m) from theta = 0 to theta (rad), unchecked."""
        return spiral.unchecked_arc_length(theta, self.b)

    def _theta(self, length, rough):
        """Theta (rad) at spiral arc length max(length, 0) (m), unchecked."""
        length = np.asarray(length, dtype=float)
        return spiral.unchecked_theta_from_arc_length(np.maximum(length, 0.0, out=length),
                                                      self.b, rough)

    def polar_form(self):
        """
        Return (cx, cy, rho0, rho1, alpha0, omega) of this piece.

        Every segment is written as X(p) = C + rho(p) (cos a, sin a) with rho = rho0 + rho1 p and
        a = alpha0 + omega p, so dX/dp = rho1 (cos a, sin a) + omega rho (-sin a, cos a).
        """
        return (0.0, 0.0, 0.0, self.mirror * self.b, 0.0, 1.0)

    def point_and_dpoint(self, p):
        """Return (point (m), d point / d p (m/rad)), each p.shape + (2,), sharing the trig."""
        c = np.cos(p)
        s = np.sin(p)
        mb = self.mirror * self.b
        point = np.stack((mb * p * c, mb * p * s), axis=-1)
        return point, np.stack((mb * (c - p * s), mb * (s + p * c)), axis=-1)

    def tangent(self, p):
        """Return the unit tangent in the direction of motion."""
        # coil-in: -dP/dtheta; coil-out: -(dP/dtheta) of the mirrored spiral moving outward.
        return -spiral.tangent(p)

    def tangent_angle(self, p):
        """Return the continuous polar angle (rad) of the direction of motion."""
        return spiral.tangent_angle(p) + math.pi

    @property
    def max_abs_curvature(self) -> float:
        """Return the largest |curvature| (1/m): at the smallest theta (it decreases in theta)."""
        return float(spiral.curvature(min(self.theta_start, self.theta_end), self.b))


@dataclass(frozen=True)
class CoilInSpiral(_SpiralPiece):
    """
    Coil-in piece of r = b * theta, b = pitch / (2 pi), from theta_start down to theta_end.

    theta_start may be inf (the spiral extends without end behind). Local arc length
    u = L(theta_end) - L(theta) <= 0 (u = 0 at the end); native parameter p = theta.

    Pitch 1 m: at theta = 2 pi and 4 pi the spiral crosses the x axis at r = 1 m and 2 m, one
    ring apart; this piece runs inward to the centre, where u = 0.

    >>> import math
    >>> piece = CoilInSpiral(pitch=1.0, theta_start=math.inf, theta_end=0.0)
    >>> piece.point(np.array([2.0, 4.0]) * math.pi).round(12) + 0.0
    array([[1., 0.],
           [2., 0.]])
    >>> piece.u_min, piece.u_max, float(piece.param(np.array(0.0)))
    (-inf, 0.0, 0.0)
    """

    theta_start: float = math.inf
    theta_end: float = 0.0
    kind: int = field(default=SEGMENT_COIL_IN, init=False)
    mirror: float = field(default=1.0, init=False, repr=False)

    def __post_init__(self):
        super().__post_init__()
        if not self.theta_start > self.theta_end or not math.isfinite(self.theta_end):
            raise ValueError('coil-in needs theta_start > theta_end with theta_end finite')

    @property
    def u_min(self) -> float:
        if math.isinf(self.theta_start):
            return -math.inf
        return float(self._arc(self.theta_end) - self._arc(self.theta_start))

    @property
    def u_max(self) -> float:
        return 0.0

    def param(self, u, rough=False):
        """Return theta (rad) at local arc length u (m, <= 0); ``rough``: to ~1e-8 only."""
        return self._theta(self._arc(self.theta_end) - u, rough)

    def u_of(self, p):
        return self._arc(self.theta_end) - self._arc(p)

    def du_dp(self, p):
        return -self.b * np.sqrt(1.0 + p * p)

    def curvature(self, p):
        return -spiral.curvature(p, self.b)

    @property
    def p_sign(self) -> float:
        """Return -1: theta decreases along the direction of motion."""
        return -1.0

    @property
    def p_range(self):
        """Return (lowest, highest) native parameter (theta) on the piece."""
        return (self.theta_end, self.theta_start)


@dataclass(frozen=True)
class CoilOutSpiral(_SpiralPiece):
    """
    Coil-out piece: point reflection of r = b * theta through the origin, theta increasing.

    From theta_start up to theta_end (may be inf). Local arc length u = L(theta) - L(theta_start)
    >= 0; native parameter p = theta. Its direction of motion at theta equals the coil-in
    direction at the same theta (the reflection maps the coil-in point A(theta) to -A(theta)).

    Pitch 1 m: at theta = 2 pi the piece is at -(1, 0) and moves along
    -dP/dtheta / |dP/dtheta| = -(1, 2 pi) / sqrt(1 + 4 pi^2), as the coil-in spiral does there.

    >>> import math
    >>> theta = 2.0 * math.pi
    >>> piece = CoilOutSpiral(pitch=1.0, theta_start=theta)
    >>> piece.point(np.array(theta)).round(12) + 0.0
    array([-1.,  0.])
    >>> expected = -np.array([1.0, theta]) / math.hypot(1.0, theta)
    >>> bool(np.allclose(piece.tangent(np.array(theta)), expected, rtol=0, atol=1e-15))
    True
    """

    theta_start: float = 0.0
    theta_end: float = math.inf
    # the segment code reported on it: SEGMENT_COIL_OUT behind two arcs, 1 + pieces in general
    kind: int = SEGMENT_COIL_OUT
    mirror: float = field(default=-1.0, init=False, repr=False)

    def __post_init__(self):
        super().__post_init__()
        if not self.theta_end > self.theta_start or not math.isfinite(self.theta_start):
            raise ValueError('coil-out needs theta_end > theta_start with theta_start finite')

    @property
    def u_min(self) -> float:
        return 0.0

    @property
    def u_max(self) -> float:
        if math.isinf(self.theta_end):
            return math.inf
        return float(self._arc(self.theta_end) - self._arc(self.theta_start))

    def param(self, u, rough=False):
        """Return theta (rad) at local arc length u (m, >= 0); ``rough``: to ~1e-8 only."""
        return self._theta(self._arc(self.theta_start) + u, rough)

    def u_of(self, p):
        return self._arc(p) - self._arc(self.theta_start)

    def du_dp(self, p):
        return self.b * np.sqrt(1.0 + p * p)

    def curvature(self, p):
        return spiral.curvature(p, self.b)

    @property
    def p_sign(self) -> float:
        """Return +1: theta increases along the direction of motion."""
        return 1.0

    @property
    def p_range(self):
        """Return (lowest, highest) native parameter (theta) on the piece."""
        return (self.theta_start, self.theta_end)


class _ByArcLength:
    """What the pieces whose native parameter is their local arc length share (p = u)."""

    u_min = 0.0
    #: The native parameter grows with the local arc length.
    p_sign = 1.0

    @property
    def u_max(self) -> float:
        return self.length

    @property
    def p_range(self):
        """Return (lowest, highest) native parameter (local arc length)."""
        return (0.0, self.length)

    def param(self, u, rough=False):
        """Return the native parameter (the local arc length u itself)."""
        return np.asarray(u, dtype=float)

    def u_of(self, p):
        return p

    def du_dp(self, p):
        return np.ones_like(p)


@dataclass(frozen=True, eq=False)
class ArcPiece(_ByArcLength):
    """
    Circular arc segment of a path.

    centre (m, (2,)), radius (m), start_angle (rad, polar angle of the start point about the
    centre), sweep_angle (rad, signed, + = counter-clockwise). Local arc length u in
    [0, radius * |sweep_angle|]; native parameter p = u. ``kind`` is the segment code reported
    for handles on it (SEGMENT_ARC1 or SEGMENT_ARC2).

    A quarter circle of radius 2 m about (1, 2), clockwise from (3, 2): pi m long, it ends at
    (1, 0); it starts heading in -y and turns right (curvature -1 / 2).

    >>> import math
    >>> arc = ArcPiece((1.0, 2.0), 2.0, 0.0, -math.pi / 2.0, kind=SEGMENT_ARC2)
    >>> arc.length == math.pi
    True
    >>> arc.point(np.array([0.0, math.pi])).round(12) + 0.0
    array([[3., 2.],
           [1., 0.]])
    >>> arc.tangent(np.array(0.0)).round(12) + 0.0, float(arc.curvature(np.array(0.0)))
    (array([ 0., -1.]), -0.5)
    """

    center: np.ndarray
    radius: float
    start_angle: float
    sweep_angle: float
    kind: int = SEGMENT_ARC1

    def __post_init__(self):
        center = np.asarray(self.center, dtype=float).reshape(2)
        if not np.all(np.isfinite(center)):
            raise ValueError('arc centre must be finite')
        object.__setattr__(self, 'center', center)
        if not math.isfinite(self.radius) or self.radius <= 0.0:
            raise ValueError(f'arc radius must be finite and positive, got {self.radius!r}')
        if not math.isfinite(self.start_angle) or not math.isfinite(self.sweep_angle):
            raise ValueError('arc angles must be finite')
        if self.sweep_angle == 0.0:
            raise ValueError('arc sweep_angle must be non-zero')

    @property
    def sign(self) -> float:
        return 1.0 if self.sweep_angle > 0.0 else -1.0

    @property
    def max_abs_curvature(self) -> float:
        """Return 1 / radius (1/m)."""
        return 1.0 / self.radius

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep_angle)

    def _angle(self, p):
        return self.start_angle + self.sign * p / self.radius

    def point(self, p):
        a = self._angle(p)
        return np.stack((self.center[0] + self.radius * np.cos(a),
                         self.center[1] + self.radius * np.sin(a)), axis=-1)

    def tangent(self, p):
        a = self._angle(p)
        return np.stack((-self.sign * np.sin(a), self.sign * np.cos(a)), axis=-1)

    def polar_form(self):
        """Return (cx, cy, rho0, rho1, alpha0, omega): see ``_SpiralPiece.polar_form``."""
        return (float(self.center[0]), float(self.center[1]), self.radius, 0.0,
                self.start_angle, self.sign / self.radius)

    def point_and_dpoint(self, p):
        """Return (point (m), unit tangent), each p.shape + (2,), sharing the trig."""
        a = self._angle(p)
        c = np.cos(a)
        s = np.sin(a)
        point = np.stack((self.center[0] + self.radius * c, self.center[1] + self.radius * s),
                         axis=-1)
        return point, np.stack((-self.sign * s, self.sign * c), axis=-1)

    def tangent_angle(self, p):
        return self._angle(p) + self.sign * 0.5 * math.pi

    def curvature(self, p):
        return np.full_like(np.asarray(p, dtype=float), self.sign / self.radius)


@dataclass(frozen=True, eq=False)
class LinePiece(_ByArcLength):
    """
    Straight segment of a path from ``start`` to ``end`` (m, (2,) each).

    Local arc length u in [0, length]; native parameter p = u; curvature 0. ``kind`` is the
    segment code reported for handles on it.

    3 m from (1, 1) to (1, 4): half way at (1, 2.5), heading +y.

    >>> line = LinePiece((1.0, 1.0), (1.0, 4.0))
    >>> line.length, line.point(np.array(1.5)).tolist(), line.tangent(np.array(0.0)).tolist()
    (3.0, [1.0, 2.5], [0.0, 1.0])
    """

    start: np.ndarray
    end: np.ndarray
    kind: int = SEGMENT_ARC1

    def __post_init__(self):
        for name in ('start', 'end'):
            value = np.asarray(getattr(self, name), dtype=float).reshape(2)
            if not np.all(np.isfinite(value)):
                raise ValueError(f'line {name} must be finite')
            object.__setattr__(self, name, value)
        if not self.length > 0.0:
            raise ValueError('a line needs distinct start and end')

    @property
    def length(self) -> float:
        return float(np.hypot(*(self.end - self.start)))

    @property
    def _angle(self) -> float:
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])

    max_abs_curvature = 0.0

    def point(self, p):
        p = np.asarray(p, dtype=float)
        return self.start + p[..., None] * ((self.end - self.start) / self.length)

    def tangent(self, p):
        direction = (self.end - self.start) / self.length
        return np.broadcast_to(direction, np.shape(p) + (2,)).copy()

    def polar_form(self):
        """Return (cx, cy, rho0, rho1, alpha0, omega): X = start + p (cos a, sin a)."""
        return (float(self.start[0]), float(self.start[1]), 0.0, 1.0, self._angle, 0.0)

    def point_and_dpoint(self, p):
        """Return (point (m), unit tangent), each p.shape + (2,)."""
        return self.point(p), self.tangent(p)

    def tangent_angle(self, p):
        return np.full(np.shape(p), self._angle)

    def curvature(self, p):
        return np.zeros(np.shape(p))
