"""
Piecewise planar paths parameterised by arc length s (m), increasing in the direction of motion.

Segments: a coil-in piece of the spiral r = b * theta traversed with theta decreasing (clockwise,
inward), a coil-out piece (the point reflection of the coil-in spiral through the origin,
traversed outward with theta increasing, counter-clockwise) and circular arcs. Every segment has
a local arc length u in [u_min, u_max] and a native parameter p (theta for spirals, u for arcs)
in which points are cheap; ``PiecewisePath`` places the segments end to end (s = offset + u).
Curvature is signed: > 0 when the path turns left (counter-clockwise).

The interface of ``PiecewisePath`` that the chain solver uses, and the only one it may use:

* by arc length s: ``position``, ``tangent``, ``curvature``, ``s_min``, ``s_max``,
  ``max_abs_curvature``, ``n_segments``;
* in native parameters (segment index, p): ``locate`` (s -> index, p), ``s_of`` (back),
  ``points_at`` (points and dX/dp), ``curvature_at``, ``tangent_angle_at``, and the
  per-segment constants ``native_tables`` (``NativeTables``: polar form, parameter ranges and
  directions, arc flags, tangent angles at the segment ends).

Everything else (the segment classes' methods, ``_check``, ``_eval``) is this module's own.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from . import spiral

SEGMENT_COIL_IN = 0
SEGMENT_ARC1 = 1
SEGMENT_ARC2 = 2
SEGMENT_COIL_OUT = 3

__all__ = ['ArcPiece', 'coil_in_path', 'CoilInSpiral', 'CoilOutSpiral', 'NativeTables',
           'PiecewisePath', 'SEGMENT_ARC1', 'SEGMENT_ARC2', 'SEGMENT_COIL_IN',
           'SEGMENT_COIL_OUT', 'turnaround_path']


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
    """

    theta_start: float = 0.0
    theta_end: float = math.inf
    kind: int = field(default=SEGMENT_COIL_OUT, init=False)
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


@dataclass(frozen=True, eq=False)
class ArcPiece:
    """
    Circular arc segment of a path.

    centre (m, (2,)), radius (m), start_angle (rad, polar angle of the start point about the
    centre), sweep_angle (rad, signed, + = counter-clockwise). Local arc length u in
    [0, radius * |sweep_angle|]; native parameter p = u. ``kind`` is the segment code reported
    for handles on it (SEGMENT_ARC1 or SEGMENT_ARC2).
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

    @property
    def u_min(self) -> float:
        return 0.0

    @property
    def u_max(self) -> float:
        return self.length

    def param(self, u, rough=False):
        """Return the native parameter (the local arc length u itself)."""
        return np.asarray(u, dtype=float)

    def u_of(self, p):
        return p

    def du_dp(self, p):
        return np.ones_like(p)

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

    @property
    def p_sign(self) -> float:
        """Return +1: the native parameter is the local arc length."""
        return 1.0

    @property
    def p_range(self):
        """Return (lowest, highest) native parameter (local arc length)."""
        return (0.0, self.length)

    def tangent_angle(self, p):
        return self._angle(p) + self.sign * 0.5 * math.pi

    def curvature(self, p):
        return np.full_like(np.asarray(p, dtype=float), self.sign / self.radius)


@dataclass(frozen=True, eq=False)
class NativeTables:
    """
    Per-segment constants of a path in the segments' native parameters p, n = n_segments.

    polar (6, n): rows (cx, cy, rho0, rho1, alpha0, omega) of each segment's polar form
    X(p) = C + rho (cos a, sin a), rho = rho0 + rho1 p (m), a = alpha0 + omega p (rad), so
    dX/dp = rho1 (cos a, sin a) + omega rho (-sin a, cos a); lower, upper (n,): the range of p
    on the segment (may be infinite); sign (n,): +1 where p grows along the direction of motion,
    -1 where it falls; is_arc (n,) bool; start_angle, end_angle (n,): tangent angle (rad,
    continuous within the segment) where the motion enters and leaves it (0 at an infinite end).
    Read-only arrays.
    """

    polar: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    sign: np.ndarray
    is_arc: np.ndarray
    start_angle: np.ndarray
    end_angle: np.ndarray


def _native_tables(segments):
    start_angle = np.zeros(len(segments))
    end_angle = np.zeros(len(segments))
    for i, seg in enumerate(segments):
        lo, hi = seg.p_range
        p_start, p_end = (hi, lo) if seg.p_sign < 0 else (lo, hi)
        if math.isfinite(p_start):
            start_angle[i] = float(seg.tangent_angle(np.asarray(p_start)))
        if math.isfinite(p_end):
            end_angle[i] = float(seg.tangent_angle(np.asarray(p_end)))
    tables = NativeTables(
        polar=np.array([seg.polar_form() for seg in segments]).T,
        lower=np.array([seg.p_range[0] for seg in segments]),
        upper=np.array([seg.p_range[1] for seg in segments]),
        sign=np.array([seg.p_sign for seg in segments]),
        is_arc=np.array([isinstance(seg, ArcPiece) for seg in segments]),
        start_angle=start_angle, end_angle=end_angle)
    for name in ('polar', 'lower', 'upper', 'sign', 'is_arc', 'start_angle', 'end_angle'):
        getattr(tables, name).setflags(write=False)
    return tables


class PiecewisePath:
    """
    Segments placed end to end, parameterised by arc length s (m) in the direction of motion.

    ``s_origin`` is the path s at local u = 0 of the first segment (its end for a coil-in first
    segment, its start otherwise). Segment i covers [s_start[i], s_end[i]]; s_min may be -inf
    (coil-in spiral without end behind) and s_max may be +inf (coil-out spiral). All methods take
    s of any shape (...) and reject s outside [s_min, s_max] (ValueError); points are (..., 2).
    Joints are checked for G1 continuity (same point and tangent) at construction.
    """

    def __init__(self, segments, s_origin: float = 0.0, joint_tol: float = 1e-9):
        segments = tuple(segments)
        if not segments:
            raise ValueError('a path needs at least one segment')
        if not math.isfinite(s_origin):
            raise ValueError('s_origin must be finite')
        offsets = [float(s_origin)]
        for i in range(1, len(segments)):
            prev, seg = segments[i - 1], segments[i]
            if not math.isfinite(prev.u_max) or not math.isfinite(seg.u_min):
                raise ValueError(f'segment {i - 1} / {i}: only the first segment may extend '
                                 'to -inf and only the last to +inf')
            offsets.append(offsets[-1] + prev.u_max - seg.u_min)
        self.segments = segments
        self.offsets = np.array(offsets)
        self.s_start = np.array([o + seg.u_min for o, seg in zip(offsets, segments)])
        self.s_end = np.array([o + seg.u_max for o, seg in zip(offsets, segments)])
        self.joints = self.s_end[:-1].copy()
        self.kinds = np.array([seg.kind for seg in segments], dtype=np.uint8)
        #: largest |curvature| (1/m) anywhere on the path (inf for a spiral down to theta = 0)
        self.max_abs_curvature = max(seg.max_abs_curvature for seg in segments)
        #: per-segment constants in native parameters (``NativeTables``)
        self.native_tables = _native_tables(segments)
        for i in range(1, len(segments)):
            a, b = segments[i - 1], segments[i]
            pa = a.param(np.asarray(a.u_max))
            pb = b.param(np.asarray(b.u_min))
            gap = float(np.linalg.norm(a.point(pa) - b.point(pb)))
            turn = float(np.linalg.norm(a.tangent(pa) - b.tangent(pb)))
            if gap > joint_tol * max(1.0, float(np.linalg.norm(a.point(pa)))) or turn > 1e-7:
                raise ValueError(f'joint {i - 1}/{i} is not G1: gap {gap:.3g} m, '
                                 f'tangent jump {turn:.3g}')

    @property
    def n_segments(self) -> int:
        """Return the number of segments."""
        return len(self.segments)

    @property
    def s_min(self) -> float:
        return float(self.s_start[0])

    @property
    def s_max(self) -> float:
        return float(self.s_end[-1])

    def _check(self, s):
        s = np.asarray(s, dtype=float)
        if s.size:
            lo, hi = float(s.min()), float(s.max())     # NaN propagates into both
            if math.isnan(lo) or math.isnan(hi):
                raise ValueError('s must not be NaN')
            if lo < self.s_min or hi > self.s_max:
                raise ValueError(f's outside the path [{self.s_min}, {self.s_max}]')
        return s

    def locate(self, s, rough=False):
        """
        Return (segment index (int array), native parameter p) for s, both of shape s.shape.

        p is theta (rad) on spiral segments and the local arc length (m) on arcs; ``rough``
        trades the last digits of theta (~1e-8 relative) for speed (starting guesses).
        """
        s = self._check(s)
        if len(self.segments) == 1:
            seg = self.segments[0]
            return np.zeros(s.shape, dtype=np.intp), seg.param(s - self.offsets[0], rough)
        idx = np.searchsorted(self.joints, s, side='right')
        p = np.empty(s.shape)
        for i, seg in enumerate(self.segments):
            mask = idx == i
            if mask.any():
                p[mask] = seg.param(s[mask] - self.offsets[i], rough)
        return idx, p

    def s_of(self, index, p) -> np.ndarray:
        """Return the path arc length s (m) of native parameter p on segments ``index``."""
        index = np.asarray(index)
        p = np.asarray(p, dtype=float)
        if len(self.segments) == 1:
            return self.offsets[0] + self.segments[0].u_of(p)
        out = np.empty(p.shape)
        for i, seg in enumerate(self.segments):
            mask = index == i
            if mask.any():
                out[mask] = self.offsets[i] + seg.u_of(p[mask])
        return out

    def _by_segment(self, index, p, method, width):
        """Evaluate segment ``method`` at native parameters p on segments ``index``."""
        if len(self.segments) == 1:
            return getattr(self.segments[0], method)(p)
        out = np.empty(p.shape + ((width,) if width else ()))
        for i, seg in enumerate(self.segments):
            mask = index == i
            if mask.any():
                out[mask] = getattr(seg, method)(p[mask])
        return out

    def points_at(self, index, p):
        """
        Return (points (m), dX/dp) at native parameters p on segments ``index``.

        Each of shape p.shape + (2,); dX/dp in m/rad on spirals, the unit tangent on arcs.
        """
        if len(self.segments) == 1:
            return self.segments[0].point_and_dpoint(p)
        point = np.empty(p.shape + (2,))
        deriv = np.empty(p.shape + (2,))
        for i, seg in enumerate(self.segments):
            mask = index == i
            if mask.any():
                point[mask], deriv[mask] = seg.point_and_dpoint(p[mask])
        return point, deriv

    def curvature_at(self, index, p) -> np.ndarray:
        """Return the signed curvature (1/m) at native parameters p on segments ``index``."""
        return self._by_segment(index, p, 'curvature', 0)

    def tangent_angle_at(self, index, p) -> np.ndarray:
        """Return the tangent angle (rad, continuous within a segment) at (index, p)."""
        return self._by_segment(index, p, 'tangent_angle', 0)

    def segment_index(self, s) -> np.ndarray:
        """Return the index of the segment holding s (a joint belongs to the later one)."""
        s = self._check(s)
        return np.searchsorted(self.joints, s, side='right')

    def segment(self, s) -> np.ndarray:
        """Return the segment kind (uint8, SEGMENT_*) at s."""
        return self.kinds[self.segment_index(s)]

    def _eval(self, s, method, width):
        s = self._check(s)
        if len(self.segments) == 1:
            seg = self.segments[0]
            return getattr(seg, method)(seg.param(s - self.offsets[0]))
        idx = np.searchsorted(self.joints, s, side='right')
        out = np.empty(s.shape + ((width,) if width else ()))
        for i, seg in enumerate(self.segments):
            mask = idx == i
            if mask.any():
                out[mask] = getattr(seg, method)(seg.param(s[mask] - self.offsets[i]))
        return out

    def position(self, s) -> np.ndarray:
        """Return the point (m), shape s.shape + (2,)."""
        return self._eval(s, 'point', 2)

    def tangent(self, s) -> np.ndarray:
        """Return the unit tangent in the direction of motion, shape s.shape + (2,)."""
        return self._eval(s, 'tangent', 2)

    def curvature(self, s) -> np.ndarray:
        """Return the signed curvature in 1/m (> 0 turning left), shape s.shape."""
        return self._eval(s, 'curvature', 0)

    def tangent_angle(self, s) -> np.ndarray:
        """Return the polar angle (rad) of the tangent, continuous within a segment."""
        return self._eval(s, 'tangent_angle', 0)


def coil_in_path(pitch: float, theta_origin: float = 0.0) -> PiecewisePath:
    """
    Coil-in spiral alone, r = b * theta from theta = inf down to theta = 0.

    s = L(theta_origin) - L(theta): s = 0 at theta_origin (e.g. the head's start), s_max at the
    centre theta = 0, s_min = -inf.
    """
    b = spiral.spiral_b(pitch)
    if not math.isfinite(theta_origin) or theta_origin < 0.0:
        raise ValueError(f'theta_origin must be finite and >= 0, got {theta_origin!r}')
    seg = CoilInSpiral(pitch=pitch, theta_start=math.inf, theta_end=0.0)
    return PiecewisePath([seg], s_origin=float(spiral.unchecked_arc_length(theta_origin, b)))


def turnaround_path(pitch: float, curve) -> PiecewisePath:
    """
    Coil-in spiral -> arc1 -> arc2 -> coil-out spiral for an ``s_curve.SCurve``.

    s = 0 where the head enters arc1 (the entry point A); coil-in for s < 0, the arcs on
    [0, total_length], coil-out beyond.
    """
    segs = [
        CoilInSpiral(pitch=pitch, theta_start=math.inf, theta_end=curve.entry_theta),
        ArcPiece(curve.arc1.center, curve.arc1.radius, curve.arc1.start_angle,
                 curve.arc1.sweep_angle, kind=SEGMENT_ARC1),
        ArcPiece(curve.arc2.center, curve.arc2.radius, curve.arc2.start_angle,
                 curve.arc2.sweep_angle, kind=SEGMENT_ARC2),
        CoilOutSpiral(pitch=pitch, theta_start=curve.exit_theta, theta_end=math.inf),
    ]
    return PiecewisePath(segs, s_origin=0.0)
