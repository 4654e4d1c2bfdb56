"""
The one path: lines, circular arcs and Archimedean spirals end to end, by arc length s (m).

Angles rad, points (..., 2). Design notes: docs/kinematics.md#route
"""

import math

import numpy as np

from . import spiral
from .inputs import PATH_COORDINATE, PATH_LENGTH, PATH_PIECES, PATH_POSES
from .pieces import (ARC, ArcSpec, LINE, LineSpec, piece_rows, piece_spec, polyline_rows,
                     SPIRAL, spiral_parts, SpiralSpec)
from .turning import Turning

__all__ = ['ARC', 'ArcSpec', 'LINE', 'LineSpec', 'Route', 'SPIRAL', 'SpiralSpec']

_BUILD = object()
#: Points of a polyline closer than this (m) are one point: the resolution of every position
#: the graph answers (a 5e-324 m leg would be a direction from round-off).
POINT_RESOLUTION_M = 1e-9


class Route:
    """
    An immutable path of pieces by arc length s (m): s = 0 at its first point.

    ``position``, ``tangent``, ``piece_index`` and ``turning`` take s of any shape up to
    ``s_max`` (before 0: the extension, piece 0) and raise ValueError for NaN or s beyond the end.

    >>> route = Route.from_points([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])   # 3 m on x, 4 m on y
    >>> route.position([5.0, -1.0]).round(12).tolist(), route.piece_index([5.0, -1.0]).tolist()
    ([[3.0, 2.0], [-1.0, 0.0]], [1, 0])

    Parameters
    ----------
    table : dict
        Row tables (``pieces.piece_rows``). Build a Route with ``from_points`` (a polyline),
        ``from_pieces`` (pieces a client sends) or ``from_specs`` (trusted specs), not directly.

    Raises
    ------
    TypeError
        When called directly.

    """

    def __init__(self, table, _token=None):
        if _token is not _BUILD:
            raise TypeError('build a Route with from_points, from_pieces or from_specs')
        self._tables(table)

    @classmethod
    def from_points(cls, xy, max_length=PATH_LENGTH.high):
        """
        Return the polyline through ``xy`` (N, 2) m, near-equal points counted once.

        A point within POINT_RESOLUTION_M of the point kept before it is the same point.

        ValueError: not (N, 2) numbers, over ``PATH_POSES.high`` points, a NaN, infinite or out of
        range (``PATH_COORDINATE``) coordinate, under two distinct points, over ``max_length`` m.
        """
        try:
            xy = np.array(xy, dtype=float)
        except (TypeError, ValueError):
            raise ValueError('the points must be an (N, 2) array of numbers') from None
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise ValueError(f'the points must be an (N, 2) array, got shape {xy.shape}')
        if xy.shape[0] > PATH_POSES.high:
            raise ValueError(f'at most {PATH_POSES.high} points, got {xy.shape[0]}')
        bad = ~np.isfinite(xy).all(axis=1)
        if bad.any():
            raise ValueError(f'point {int(np.argmax(bad))} has a NaN or infinite coordinate')
        far = (np.abs(xy) > PATH_COORDINATE.high).any(axis=1)
        if far.any():
            raise ValueError(f'point {int(np.argmax(far))} is beyond the coordinate range '
                             f'{PATH_COORDINATE.range_text()}')
        xy = _distinct(xy)
        if xy.shape[0] < 2:
            raise ValueError('a path needs at least two distinct points')
        table = polyline_rows(xy)
        _check_length(table, max_length)
        return cls(table, _BUILD)

    @classmethod
    def from_pieces(cls, pieces, max_length=PATH_LENGTH.high):
        """
        Return the path of ``pieces`` (specs, dicts or PathPiece-like objects, ``piece_spec``).

        ValueError: no piece or over ``PATH_PIECES.high``, a bad piece (named), a gap over
        ``pieces.JOINT_TOL`` between two, over ``max_length`` m.
        """
        pieces = list(pieces)
        if not pieces:
            raise ValueError('a path needs at least one piece')
        if len(pieces) > PATH_PIECES.high:
            raise ValueError(f'at most {PATH_PIECES.high} pieces, got {len(pieces)}')
        specs = []
        for i, piece in enumerate(pieces):
            try:
                specs.append(piece_spec(piece))
            except ValueError as error:
                raise ValueError(f'piece {i}: {error}') from None
        table = piece_rows(specs)
        _check_length(table, max_length)
        return cls(table, _BUILD)

    @classmethod
    def from_specs(cls, specs):
        """Return the route of trusted ``specs``: no range checks, spirals may reach infinity."""
        return cls(piece_rows(specs), _BUILD)

    def _tables(self, table):
        n = table['kind'].size
        first_infinite = bool(table['ref_at_end'][0])
        lengths = np.asarray(table['length'], dtype=float)
        if first_infinite:
            ends = np.cumsum(np.concatenate(([0.0], lengths[1:])))
            starts = np.concatenate(([-math.inf], ends[:-1]))
        else:
            ends = np.cumsum(lengths)
            starts = np.concatenate(([0.0], ends[:-1]))
        at_zero = (table['start_point'][0] if not first_infinite else table['end_point'][0])
        self._kind = np.concatenate(([LINE], table['kind'])).astype(np.int8)
        ext = {'cx': at_zero[0], 'cy': at_zero[1], 'rho0': 0.0, 'rho1': 1.0,
               'alpha0': float(table['start_angle'][0]), 'omega': 0.0, 'p_lo': -math.inf,
               'p_hi': 0.0, 'sign': 1.0, 'arc_ref': 0.0, 'kappa_max': 0.0}
        col = {name: np.concatenate(([value], np.asarray(table[name], dtype=float)))
               for name, value in ext.items()}
        self.polar = np.stack([col[k] for k in ('cx', 'cy', 'rho0', 'rho1', 'alpha0', 'omega')])
        self.p_lo, self.p_hi, self.sign = col['p_lo'], col['p_hi'], col['sign']
        self._arc_ref, self._kappa_max = col['arc_ref'], col['kappa_max']
        self._abs_b = np.abs(col['rho1'])
        self._s_start = np.concatenate(([-math.inf], starts))
        self._s_end = np.concatenate(([-math.inf if first_infinite else 0.0], ends))
        self._joints = self._s_start[1:].copy()
        # one piece from infinity (the contest's coil-in): every s is on row 1
        self._one_row = n == 1 and first_infinite
        self._spiral_rows = np.flatnonzero(self._kind == SPIRAL)
        #: signed curvature (1/m) of the rows of constant curvature (arcs; 0 elsewhere)
        self._arc_curvature = np.where(self._kind == ARC, self.polar[5], 0.0)
        ref_at_end = np.concatenate(([False], table['ref_at_end']))
        # s of the native reference point: p = 0 on lines and arcs (the extension's p is s),
        # theta_ref on spirals (their start, or their end when they start at infinity)
        self._s_ref = np.where(ref_at_end, self._s_end, self._s_start)
        self._s_ref[0] = 0.0
        #: the turning prefix sums (``turning.Turning``)
        self.turns = Turning(self._kind, self.sign, self.polar[5], table, first_infinite,
                             self._spiral_rows)
        self.has_corners = self.turns.has_corners
        self.length = self.s_max = float(self._s_end[-1])
        self.s_min = -math.inf
        self.kinds = self._kind[1:].astype(np.uint8)
        self.start = np.array(at_zero, dtype=float)
        self.end = np.array(table['end_point'][-1], dtype=float)
        self.all_lines = bool((self._kind == LINE).all())
        self.max_abs_curvature = float(np.max(self._kappa_max))
        self._cos0, self._sin0 = np.cos(self.polar[4]), np.sin(self.polar[4])
        #: what the chain's Newton gathers per handle: the polar form, the native range, sign
        self.newton_table = np.vstack((self.polar, self.p_lo, self.p_hi, self.sign))
        for array in (self._kind, self.polar, self.p_lo, self.p_hi, self.sign, self._arc_ref,
                      self._kappa_max, self._abs_b, self._s_start, self._s_end, self._joints,
                      self._s_ref, self.kinds,
                      self.start, self.end, self._cos0, self._sin0, self.newton_table):
            array.setflags(write=False)

    # --- native parameters ------------------------------------------------------------------
    @property
    def pieces(self) -> int:
        """Return the number of pieces."""
        return int(self.kinds.size)

    @property
    def piece_lengths(self) -> np.ndarray:
        """Return the length (m) of every piece, (pieces,)."""
        return self._s_end[1:] - self._s_start[1:]

    def _check(self, s):
        s = np.asarray(s, dtype=float)
        if s.size:
            hi = float(s.max())
            if math.isnan(hi) or np.isnan(s).any():
                raise ValueError('s must not be NaN')
            if hi > self.s_max:
                raise ValueError(f's = {hi!r} m is beyond the end of the path '
                                 f'(length {self.s_max!r} m)')
        return s

    def locate(self, s):
        """Return the row (0 = the extension) of each s, unchecked (a joint: the later row)."""
        if self._one_row:
            return np.ones(np.shape(s), dtype=np.intp)
        return np.searchsorted(self._joints, s, side='right')

    def rows(self, row):
        """Return ``row`` as one int when every entry is the same row (scalar coefficients)."""
        if self._one_row or isinstance(row, int):
            return 1 if self._one_row else row
        row = np.asarray(row)
        if row.ndim == 0:
            return int(row)
        if row.size and int(row.min()) == int(row.max()):
            return int(row.flat[0])
        return row

    def _spiral_parts(self, r):
        """Return ``pieces.spiral_parts`` of rows r: [(where, k)] of the handles on spirals."""
        return spiral_parts(self._kind, self._spiral_rows, r)

    def native(self, s, rough=False, row=None):
        """Return (row, native p) of each s, unchecked; ``rough``: theta to ~1e-4 (for guesses)."""
        s = np.asarray(s, dtype=float)
        row = self.locate(s) if row is None else row
        r = self.rows(row)
        p = np.asarray(s - self._s_ref[r])
        for where, k in self._spiral_parts(r):
            arc = np.asarray(self._arc_ref[k] + self.sign[k] * p[where])
            p[where] = spiral.unchecked_theta_from_arc_length(
                np.maximum(arc, 0.0, out=arc), self._abs_b[k], rough)
        return row, p

    def s_of(self, row, p):
        """Return the arc length s (m) of native parameters p on rows ``row``."""
        p = np.asarray(p, dtype=float)
        r = self.rows(row)
        s = np.asarray(self._s_ref[r] + p)
        for where, k in self._spiral_parts(r):
            arc = spiral.unchecked_arc_length(p[where], self._abs_b[k])
            s[where] = self._s_ref[k] + self.sign[k] * (arc - self._arc_ref[k])
        return s

    def points_at(self, row, p):
        """Return (points (m), dX/dp) at native parameters p on rows ``row``, each (..., 2)."""
        cx, cy, rho0, rho1, alpha0, omega = (c[self.rows(row)] for c in self.polar)
        a = alpha0 + omega * p
        c, n = np.cos(a), np.sin(a)
        rho = rho0 + rho1 * p
        points = np.stack((cx + rho * c, cy + rho * n), axis=-1)
        w = omega * rho
        return points, np.stack((rho1 * c - w * n, rho1 * n + w * c), axis=-1)

    def turning_at(self, row, p):
        """Return the turning (rad, ``turning``) at native parameters p on rows ``row``."""
        return self.turns.absolute(row, p)

    def curvature_at(self, row, p):
        """Return the signed curvature (1/m, > 0 turning left) at native parameters p."""
        p = np.asarray(p, dtype=float)
        r = self.rows(row)
        kappa = self._arc_curvature[r] + 0.0 * p
        for where, k in self._spiral_parts(r):
            kappa[where] = self.sign[k] * spiral.curvature(p[where], self._abs_b[k])
        return kappa

    # --- by arc length ----------------------------------------------------------------------
    def evaluate(self, s, row=None):
        """Return (rows, points, unit tangents of the motion) at s, unchecked; ``row`` if known."""
        s = np.asarray(s, dtype=float)
        row = self.locate(s) if row is None else row
        if self.all_lines:
            direction = np.stack((self._cos0[row], self._sin0[row]), axis=-1)
            t = s - self._s_ref[row]
            origin = np.stack((self.polar[0][row], self.polar[1][row]), axis=-1)
            return row, origin + t[..., None] * direction, direction
        row, p = self.native(s, row=row)
        points, deriv = self.points_at(row, p)
        scale = self.sign[self.rows(row)] / np.hypot(deriv[..., 0], deriv[..., 1])
        return row, points, deriv * scale[..., None]

    def position(self, s) -> np.ndarray:
        """Return the point (m) at s, shape s.shape + (2,)."""
        return self.evaluate(self._check(s))[1]

    def tangent(self, s) -> np.ndarray:
        """Return the unit vector of the direction of motion at s, shape s.shape + (2,)."""
        return self.evaluate(self._check(s))[2]

    def piece_index(self, s) -> np.ndarray:
        """Return the index (uint32) of the piece s is on; a joint belongs to the later one."""
        return piece_of_row(self.locate(self._check(s)))

    def polyline(self, max_turn=math.radians(1.0), most=PATH_POSES.high):
        """
        Return points (N, 2) m along the route: each joint (to rounding), curves every max_turn.

        Parameters
        ----------
        max_turn : float
            Largest change of direction (rad) between two points on a curved piece.
        most : int
            Points at most besides the joints: curved pieces get fewer, in proportion, when
            ``max_turn`` would give more (a many-turn spiral), so a message stays bounded.

        Returns
        -------
        numpy.ndarray
            The first point, then each piece's end; a curved piece also in between.

        >>> Route.from_points([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)]).polyline().round(12).tolist()
        [[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]

        """
        starts, ends = self._s_start[1:], self._s_end[1:]
        steps = np.ones(ends.size, dtype=np.intp)
        curved = self.kinds != LINE
        if curved.any():
            turn = self.turning(ends[curved]) - self.turning(starts[curved])
            wanted = np.ceil(turn / max_turn)
            scale = min(1.0, most / max(1.0, float(wanted.sum())))
            steps[curved] = np.maximum(1, np.floor(wanted * scale)).astype(np.intp)
        piece = np.repeat(np.arange(ends.size), steps)
        k = np.arange(piece.size) - np.repeat(np.cumsum(steps) - steps, steps) + 1  # 1 .. steps
        s = np.where(k == steps[piece], ends[piece],
                     starts[piece] + (ends - starts)[piece] * (k / steps[piece]))
        return self.position(np.minimum(np.concatenate(([0.0], s)), self.s_max))

    def turning(self, s) -> np.ndarray:
        """Return the total absolute change of direction (rad) from s = 0 up to s, corners too."""
        row, p = self.native(self._check(s))
        return self.turning_at(row, p)


def _distinct(xy):
    """Return ``xy`` without the points within POINT_RESOLUTION_M of the point kept before."""
    near = np.hypot(*np.diff(xy, axis=0).T) <= POINT_RESOLUTION_M
    if not near.any():
        return xy
    keep = [0]
    for i in range(1, xy.shape[0]):     # rare: each point against the last one kept
        if math.hypot(*(xy[i] - xy[keep[-1]])) > POINT_RESOLUTION_M:
            keep.append(i)
    return xy[keep]


def piece_of_row(row):
    """Return the piece index (uint32) of internal rows: row - 1, the extension counting as 0."""
    return np.maximum(np.asarray(row, dtype=np.int64) - 1, 0).astype(np.uint32)


def _check_length(table, max_length):
    length = float(np.sum(table['length']))
    if not length <= max_length:
        raise ValueError(f'the path is {length:.6g} m long, longer than the cap of '
                         f'{max_length:g} m')
