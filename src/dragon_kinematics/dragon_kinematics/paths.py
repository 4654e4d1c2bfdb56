"""
Piecewise planar paths parameterised by arc length s (m), increasing in the direction of motion.

``PiecewisePath`` places pieces (``path_pieces``: coil-in and coil-out spiral pieces, circular
arcs) end to end, s = offset + u with u each piece's local arc length; ``coil_in_path`` and
``turnaround_path`` build the contest's two paths. Curvature is signed: > 0 when the path
turns left (counter-clockwise).

The interface of ``PiecewisePath`` that the chain solver uses, and the only one it may use:

* by arc length s: ``position``, ``tangent``, ``curvature``, ``s_min``, ``s_max``,
  ``max_abs_curvature``, ``n_segments``;
* in native parameters (segment index, p: theta in rad on spirals, local arc length in m on
  arcs): ``locate`` (s -> index, p), ``s_of`` (back), ``points_at`` (points and dX/dp),
  ``curvature_at``, ``tangent_angle_at``, and the per-segment constants ``native_tables``
  (``NativeTables``: polar form, parameter ranges and directions, arc flags, tangent angles
  at the segment ends).

The pieces' own methods, ``_check`` and ``_eval`` are this module's business.
"""

from dataclasses import dataclass
import math

import numpy as np

from . import spiral
from .path_pieces import (ArcPiece, CoilInSpiral, CoilOutSpiral, LinePiece, SEGMENT_ARC1,
                          SEGMENT_ARC2, SEGMENT_COIL_IN, SEGMENT_COIL_OUT)

# The pieces are part of this module's public interface (built by hand in tests and examples).
__all__ = ['ArcPiece', 'coil_in_path', 'CoilInSpiral', 'CoilOutSpiral', 'LinePiece',
           'NativeTables', 'PiecewisePath', 'SEGMENT_ARC1', 'SEGMENT_ARC2', 'SEGMENT_COIL_IN',
           'SEGMENT_COIL_OUT', 'turnaround_path', 'turnaround_pieces']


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

    The turnaround: coil-in spiral (theta falls along the motion), two arcs (p = u), coil-out:

    >>> from dragon_kinematics.s_curve import s_curve
    >>> tables = turnaround_path(1.7, s_curve(1.7)).native_tables
    >>> tables.is_arc, tables.sign
    (array([False,  True,  True, False]), array([-1.,  1.,  1.,  1.]))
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

    A half circle of radius 5 m about the origin, counter-clockwise from (5, 0): a quarter of
    the way round (s = 5 pi / 2) it is at (0, 5), heading in -x; its curvature is 1 / 5.

    >>> import math
    >>> half = PiecewisePath([ArcPiece((0.0, 0.0), 5.0, 0.0, math.pi)])
    >>> half.s_min, round(half.s_max, 12) == round(5.0 * math.pi, 12)
    (0.0, True)
    >>> half.position(2.5 * math.pi).round(12) + 0.0, half.tangent(2.5 * math.pi).round(12) + 0.0
    (array([0., 5.]), array([-1.,  0.]))
    >>> float(half.curvature(1.0))
    0.2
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

        A joint belongs to the later segment; ``kinds[index]`` is the segment kind there.  p is
        theta (rad) on spiral segments and the local arc length (m) on arcs; ``rough``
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

    The contest's coil-in from ring 16 (theta = 32 pi, r = 16 x 0.55 m = 8.8 m): s_max is the
    spiral's length from there to the centre, L = (b / 2)(theta sqrt(1 + theta^2) + asinh theta).

    >>> import math
    >>> path = coil_in_path(0.55, 32.0 * math.pi)
    >>> path.position(0.0).round(9) + 0.0
    array([8.8, 0. ])
    >>> b, theta = 0.55 / (2.0 * math.pi), 32.0 * math.pi
    >>> length = b / 2.0 * (theta * math.hypot(1.0, theta) + math.asinh(theta))
    >>> abs(path.s_max - length) < 1e-9
    True
    """
    b = spiral.spiral_b(pitch)
    if not math.isfinite(theta_origin) or theta_origin < 0.0:
        raise ValueError(f'theta_origin must be finite and >= 0, got {theta_origin!r}')
    seg = CoilInSpiral(pitch=pitch, theta_start=math.inf, theta_end=0.0)
    return PiecewisePath([seg], s_origin=float(spiral.unchecked_arc_length(theta_origin, b)))


def turnaround_pieces(pitch: float, curve) -> list:
    """
    Return the pieces of the turnaround: coil-in spiral, ``curve.arcs`` in order, coil-out.

    Each ``s_curve.Arc`` becomes an ArcPiece and each ``s_curve.Segment`` a LinePiece, their
    segment codes 1, 2, ... in order (SEGMENT_ARC1, SEGMENT_ARC2 for the contest's two arcs);
    the coil-out spiral's code follows the last (SEGMENT_COIL_OUT behind two arcs). A third arc
    or a line between the arcs is one more entry of ``curve.arcs``.

    >>> from dragon_kinematics.s_curve import s_curve
    >>> [piece.kind for piece in turnaround_pieces(1.7, s_curve(1.7))]
    [0, 1, 2, 3]
    """
    from .s_curve import Arc
    pieces = [CoilInSpiral(pitch=pitch, theta_start=math.inf, theta_end=curve.entry_theta)]
    for i, piece in enumerate(curve.arcs):
        kind = SEGMENT_ARC1 + i
        if isinstance(piece, Arc):
            pieces.append(ArcPiece(piece.center, piece.radius, piece.start_angle,
                                   piece.sweep_angle, kind=kind))
        else:
            pieces.append(LinePiece(piece.start, piece.end, kind=kind))
    pieces.append(CoilOutSpiral(pitch=pitch, theta_start=curve.exit_theta, theta_end=math.inf,
                                kind=SEGMENT_ARC1 + len(curve.arcs)))
    return pieces


def turnaround_path(pitch: float, curve) -> PiecewisePath:
    """
    Coil-in spiral -> the pieces of ``curve`` (arc1 -> arc2) -> coil-out spiral.

    ``curve``: an ``s_curve.SCurve`` (``turnaround_pieces``). s = 0 where the head enters the
    first piece (the entry point A); coil-in for s < 0, the S-curve on [0, total_length],
    coil-out beyond.

    >>> from dragon_kinematics.s_curve import s_curve
    >>> curve = s_curve(1.7)
    >>> path = turnaround_path(1.7, curve)
    >>> path.kinds                                      # SEGMENT_COIL_IN, ARC1, ARC2, COIL_OUT
    array([0, 1, 2, 3], dtype=uint8)
    >>> bool(np.allclose(path.position([0.0, curve.total_length]),
    ...                  [curve.entry_point, curve.exit_point], rtol=0, atol=1e-12))
    True
    """
    return PiecewisePath(turnaround_pieces(pitch, curve), s_origin=0.0)
