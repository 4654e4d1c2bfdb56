"""
A path of your own: lines, circular arcs and Archimedean spirals end to end, by arc length s.

``Route`` is what a robot stack sends: a polyline (the positions of a ``nav_msgs/Path``,
``Route.from_points``) or a sequence of pieces (``dragon_msgs/msg/PathPiece``: line, arc, spiral;
``Route.from_pieces``). s = 0 at the first point and s = ``length`` at the last; for s < 0 the
path continues straight back along the first piece's start tangent (the *extension*: the chain
starts lined up behind the head). Unlike ``paths.PiecewisePath`` the joints need not be tangent:
corners are allowed. Lengths m, angles rad, points (..., 2) in the dragon's frame.

Pieces: LINE from ``start`` to ``end``; ARC about ``center`` of ``radius`` from the polar angle
``start_angle`` sweeping ``sweep_angle`` (counter-clockwise > 0, 0 < |sweep_angle| <= 2 pi);
SPIRAL r = pitch / (2 pi) theta about ``center`` from the polar angle ``theta_start`` to
``theta_end`` (theta_end < theta_start: inward, clockwise). A negative pitch is the point
reflection of that spiral through its centre (the contest's coil-out). Pieces must join within
1e-6 m: a line's ends are moved onto its neighbours' (lines are free), arcs and spirals keep
their centre and angles, so the path may jump by at most 1e-6 m where two of those meet.

Internally piece 0 is the extension and user piece i is row i + 1 of the tables; ``piece_index``
reports user pieces, the extension counting as piece 0. ``turning(s)`` is the total absolute
turning of the tangent up to s (corners included), which the chain placement certifies its
answers with (``route_chain``). Written by hand: no library evaluates a path of mixed pieces by
arc length with corners and total turning.
"""

from collections.abc import Mapping
from dataclasses import dataclass
import math

import numpy as np

from . import spiral
from .arguments import real
from .inputs import (ARC_RADIUS, ARC_START_ANGLE, LINE_LENGTH, PATH_COORDINATE, PATH_LENGTH,
                     PATH_PIECES, PATH_POSES, SPIRAL_PITCH, SPIRAL_THETA)

__all__ = ['ARC', 'ArcSpec', 'JOINT_TOL', 'LINE', 'LineSpec', 'piece_spec', 'Route', 'SPIRAL',
           'SpiralSpec']

LINE, ARC, SPIRAL = 0, 1, 2
_KIND_NAMES = {LINE: 'LINE', ARC: 'ARC', SPIRAL: 'SPIRAL'}
#: Largest gap (m) allowed between the end of a piece and the start of the next.
JOINT_TOL = 1e-6


@dataclass(frozen=True)
class LineSpec:
    """
    A line piece from ``start`` to ``end`` (m, (x, y)).

    >>> Route.from_pieces([LineSpec((0.0, 0.0), (3.0, 4.0))]).length
    5.0
    """

    start: tuple
    end: tuple
    kind = LINE


@dataclass(frozen=True)
class ArcSpec:
    """
    An arc piece: ``center`` (m), ``radius`` (m), ``start_angle``, ``sweep_angle`` (rad).

    Half a circle of radius 2 m, clockwise from (2, 0) to (-2, 0) through (0, -2): 2 pi m.

    >>> import math
    >>> half = Route.from_pieces([ArcSpec((0.0, 0.0), 2.0, 0.0, -math.pi)])
    >>> half.length == 2.0 * math.pi, half.position(math.pi).round(12).tolist()
    (True, [0.0, -2.0])
    """

    center: tuple
    radius: float
    start_angle: float
    sweep_angle: float
    kind = ARC


@dataclass(frozen=True)
class SpiralSpec:
    """
    A spiral piece r = pitch / (2 pi) theta about ``center``, theta_start -> theta_end (rad).

    pitch m (negative: the spiral's point reflection through its centre). Inward from ring 2
    of a 1 m spiral (theta = 4 pi, r = 2 m) to ring 1 (r = 1 m): on the +x axis both times.

    >>> import math
    >>> coil = Route.from_pieces([SpiralSpec((0.0, 0.0), 1.0, 4.0 * math.pi, 2.0 * math.pi)])
    >>> (coil.start.round(12) + 0.0).tolist(), (coil.end.round(12) + 0.0).tolist()
    ([2.0, 0.0], [1.0, 0.0])
    """

    center: tuple
    pitch: float
    theta_start: float
    theta_end: float
    kind = SPIRAL


def _field(obj, name):
    if isinstance(obj, Mapping):
        if name not in obj:
            raise ValueError(f'no field {name!r}')
        return obj[name]
    if not hasattr(obj, name):
        raise ValueError(f'no field {name!r}')
    return getattr(obj, name)


def _point(obj, name):
    value = _field(obj, name)
    if hasattr(value, 'x') and hasattr(value, 'y'):
        x, y = value.x, value.y
    else:
        try:
            x, y = tuple(value)[:2]
        except (TypeError, ValueError):
            raise ValueError(f'{name} must be a point (x, y), got {value!r}') from None
    return (PATH_COORDINATE.check(x, f'{name}.x'), PATH_COORDINATE.check(y, f'{name}.y'))


def piece_spec(obj):
    """
    Return the LineSpec, ArcSpec or SpiralSpec that ``obj`` describes, its values checked.

    ``obj`` is a spec, a dict or any object with the fields of ``dragon_msgs/msg/PathPiece``
    (kind LINE = 0, ARC = 1, SPIRAL = 2; points as (x, y) or with .x and .y). Raises ValueError
    naming the field for a missing field, an unknown kind or a value out of its range.

    >>> piece_spec({'kind': 1, 'center': (0, 0), 'radius': 2.0, 'start_angle': 0.0,
    ...             'sweep_angle': 3.0})
    ArcSpec(center=(0.0, 0.0), radius=2.0, start_angle=0.0, sweep_angle=3.0)
    >>> piece_spec({'kind': 0, 'start': (0, 0), 'end': (0, 0)})
    Traceback (most recent call last):
        ...
    ValueError: a LINE needs distinct start and end
    """
    kind = _field(obj, 'kind')
    if kind == LINE:
        spec = LineSpec(_point(obj, 'start'), _point(obj, 'end'))
        length = math.dist(spec.start, spec.end)
        if length == 0.0:
            raise ValueError('a LINE needs distinct start and end')
        LINE_LENGTH.check(length, 'LINE length')
        return spec
    if kind == ARC:
        sweep = real('sweep_angle', _field(obj, 'sweep_angle'))
        if not 0.0 < abs(sweep) <= 2.0 * math.pi:
            raise ValueError(f'sweep_angle must be 0 < |sweep_angle| <= 2 pi, got {sweep!r}')
        return ArcSpec(_point(obj, 'center'), ARC_RADIUS.check(_field(obj, 'radius')),
                       ARC_START_ANGLE.check(_field(obj, 'start_angle')), sweep)
    if kind == SPIRAL:
        pitch = real('pitch', _field(obj, 'pitch'))
        SPIRAL_PITCH.check(abs(pitch), '|pitch|')
        spec = SpiralSpec(_point(obj, 'center'), pitch,
                          SPIRAL_THETA.check(_field(obj, 'theta_start'), 'theta_start'),
                          SPIRAL_THETA.check(_field(obj, 'theta_end'), 'theta_end'))
        if spec.theta_start == spec.theta_end:
            raise ValueError('a SPIRAL needs theta_start != theta_end')
        return spec
    raise ValueError(f'unknown piece kind {kind!r} (LINE = 0, ARC = 1, SPIRAL = 2)')


def _unit(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def _tangent_turn(angle_from, angle_to):
    """Return the signed turn (rad, in (-pi, pi]) from one tangent angle to another."""
    turn = math.remainder(angle_to - angle_from, 2.0 * math.pi)
    return math.pi if turn == -math.pi else turn


class _Row:
    """One piece's constants (the columns of ``Route``'s tables) and its end geometry."""

    def __init__(self, spec):
        self.kind = spec.kind
        getattr(self, '_' + _KIND_NAMES[spec.kind].lower())(spec)

    def _line(self, spec):
        self.set_line(np.asarray(spec.start, dtype=float), np.asarray(spec.end, dtype=float))

    def set_line(self, start, end):
        """(Re)place a line between two points."""
        delta = end - start
        self.length = float(np.hypot(*delta))
        self.origin, self.direction = start, delta / self.length
        self.radius = self.angle0 = self.rate = self.arc0 = self.kappa_max = 0.0
        self.turn_total = 0.0
        self.start_point, self.end_point = start, end
        self.start_angle = self.end_angle = math.atan2(delta[1], delta[0])

    def _arc(self, spec):
        centre = np.asarray(spec.center, dtype=float)
        sign = 1.0 if spec.sweep_angle > 0.0 else -1.0
        self.length = spec.radius * abs(spec.sweep_angle)
        self.origin, self.direction = centre, np.zeros(2)
        self.radius, self.angle0 = spec.radius, spec.start_angle
        self.rate, self.arc0 = sign / spec.radius, 0.0
        self.kappa_max, self.turn_total = 1.0 / spec.radius, abs(spec.sweep_angle)
        end = spec.start_angle + spec.sweep_angle
        self.start_point = centre + spec.radius * _unit(spec.start_angle)
        self.end_point = centre + spec.radius * _unit(end)
        self.start_angle = spec.start_angle + sign * 0.5 * math.pi
        self.end_angle = end + sign * 0.5 * math.pi

    def _spiral(self, spec):
        centre = np.asarray(spec.center, dtype=float)
        b = spec.pitch / (2.0 * math.pi)
        ts, te = float(spec.theta_start), float(spec.theta_end)
        direction = 1.0 if te > ts else -1.0
        arc_s = float(spiral.unchecked_arc_length(ts, abs(b)))
        self.length = abs(float(spiral.unchecked_arc_length(te, abs(b))) - arc_s)
        self.origin, self.direction = centre, np.zeros(2)
        self.radius, self.angle0, self.rate, self.arc0 = b, ts, direction, arc_s
        self.kappa_max = float(spiral.curvature(min(ts, te), abs(b)))
        self.turn_total = abs(float(spiral.tangent_angle(te) - spiral.tangent_angle(ts)))
        self.start_point = centre + b * ts * _unit(ts)
        self.end_point = centre + b * te * _unit(te)
        flip = 0.0 if b * direction > 0.0 else math.pi
        self.start_angle = float(spiral.tangent_angle(ts)) + flip
        self.end_angle = float(spiral.tangent_angle(te)) + flip


def _join(rows):
    """
    Check that consecutive pieces join within JOINT_TOL, then move line ends onto them.

    A line starts where the piece before it ends and ends where the next arc or spiral starts,
    so polylines and the joints of a line are exactly continuous. Raises ValueError.
    """
    for i in range(1, len(rows)):
        gap = float(np.hypot(*(rows[i - 1].end_point - rows[i].start_point)))
        if not gap <= JOINT_TOL:
            raise ValueError(f'pieces {i - 1} and {i} do not join: the gap is {gap:.3g} m '
                             f'(at most {JOINT_TOL:g} m)')
    for i, row in enumerate(rows):
        if row.kind != LINE:
            continue
        start = rows[i - 1].end_point if i > 0 else row.start_point
        end = row.end_point
        if i + 1 < len(rows) and rows[i + 1].kind != LINE:
            end = rows[i + 1].start_point
        if np.array_equal(start, row.start_point) and np.array_equal(end, row.end_point):
            continue
        if not np.hypot(*(end - start)) > 0.0:
            raise ValueError(f'piece {i}: the LINE vanishes once joined to its neighbours')
        row.set_line(np.array(start, dtype=float), np.array(end, dtype=float))


class Route:
    """
    An immutable path of pieces by arc length s (m): s = 0 at its first point, ``length`` last.

    Build it with ``from_points`` (a polyline) or ``from_pieces``. ``pieces``: the number of
    pieces; ``kinds`` (pieces,) uint8 (LINE, ARC, SPIRAL); ``start``, ``end``: its first and
    last point. ``position``, ``tangent``, ``piece_index`` and ``turning`` take s of any shape
    in (-inf, length] (before 0: the straight extension behind the first point) and raise
    ValueError for NaN or s beyond the end.

    A right angle: 3 m along +x, then 4 m along +y. At s = 5 the point is (3, 2) on piece 1,
    heading +y; 1 m before the start it is (-1, 0) on the extension (piece 0), and the tangent
    has turned by pi / 2 in all once past the corner:

    >>> route = Route.from_points([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])
    >>> route.length, route.pieces
    (7.0, 2)
    >>> route.position([5.0, -1.0]).tolist(), route.tangent(5.0).tolist()
    ([[3.0, 2.0], [-1.0, 0.0]], [0.0, 1.0])
    >>> route.piece_index([5.0, -1.0]).tolist(), round(float(route.turning(6.0)), 12)
    ([1, 0], 1.570796326795)
    """

    def __init__(self, rows, _token=None):
        if _token is not _BUILD:
            raise TypeError('build a Route with Route.from_points or Route.from_pieces')
        self._tables(rows)

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def from_points(cls, xy, max_length=PATH_LENGTH.high):
        """
        Return the polyline through ``xy`` (N, 2) m, consecutive equal points counted once.

        Raises ValueError with the reason: not an (N, 2) array of numbers, more than
        ``PATH_POSES.high`` points, a NaN or infinite coordinate (naming the point), a
        coordinate beyond ``PATH_COORDINATE``, fewer than two distinct points, or longer than
        ``max_length`` m.

        >>> Route.from_points([(0, 0), (0, 0), (1, 0)]).pieces
        1
        >>> Route.from_points([(0, 0), (float('nan'), 0)])
        Traceback (most recent call last):
            ...
        ValueError: point 1 has a NaN or infinite coordinate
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
        keep = np.concatenate(([True], (np.diff(xy, axis=0) != 0.0).any(axis=1)))
        xy = xy[keep]
        if xy.shape[0] < 2:
            raise ValueError('a path needs at least two distinct points')
        rows = _polyline_rows(xy)
        _check_length(rows, max_length)
        return cls(rows, _BUILD)

    @classmethod
    def from_pieces(cls, pieces, max_length=PATH_LENGTH.high):
        """
        Return the path of ``pieces`` (specs, dicts or PathPiece-like objects, ``piece_spec``).

        Raises ValueError with the reason: no piece or more than ``PATH_PIECES.high``, a bad
        piece (naming it), two pieces that do not join within ``JOINT_TOL``, or longer than
        ``max_length`` m.

        A quarter circle of radius 2 m, then a line back to the centre: 3.14159 + 2 m.

        >>> import math
        >>> route = Route.from_pieces([
        ...     ArcSpec((0.0, 0.0), 2.0, 0.0, math.pi / 2.0),
        ...     {'kind': LINE, 'start': (0.0, 2.0), 'end': (0.0, 0.0)}])
        >>> round(route.length, 6), route.kinds.tolist(), route.end.tolist()
        (5.141593, [1, 0], [0.0, 0.0])
        """
        pieces = list(pieces)
        if not pieces:
            raise ValueError('a path needs at least one piece')
        if len(pieces) > PATH_PIECES.high:
            raise ValueError(f'at most {PATH_PIECES.high} pieces, got {len(pieces)}')
        rows = []
        for i, piece in enumerate(pieces):
            try:
                rows.append(_Row(piece_spec(piece)))
            except ValueError as error:
                raise ValueError(f'piece {i}: {error}') from None
        _join(rows)
        table = _rows_table(rows)
        _check_length(table, max_length)
        return cls(table, _BUILD)

    def _tables(self, table):
        n = table['kind'].size
        first_angle = table['start_angle'][0]
        start = table['start_point'][0]
        ext = {'kind': LINE, 'origin': start, 'direction': _unit(first_angle), 'radius': 0.0,
               'angle0': 0.0, 'rate': 0.0, 'arc0': 0.0, 'kappa_max': 0.0, 'turn_total': 0.0,
               'length': math.inf}
        cols = {}
        for name, value in ext.items():
            col = np.asarray(table[name])
            cols[name] = np.concatenate((np.asarray(value, dtype=col.dtype)[None], col))
        self._kind = cols['kind'].astype(np.int8)
        self._origin, self._direction = cols['origin'], cols['direction']
        self._radius, self._angle0, self._rate = cols['radius'], cols['angle0'], cols['rate']
        self._arc0, self._kappa_max = cols['arc0'], cols['kappa_max']
        lengths = np.asarray(table['length'], dtype=float)
        self._s_start = np.concatenate(([-math.inf, 0.0], np.cumsum(lengths)[:-1]))
        self._s_end = np.concatenate(([0.0], np.cumsum(lengths)))
        self._joints = self._s_start[1:].copy()
        # a line's formula P = origin + (s - origin_s) direction; the extension ends at s = 0
        self._origin_s = np.where(self._kind == LINE, self._s_start, 0.0)
        self._origin_s[0] = 0.0
        corner = np.zeros(n + 1)
        turns = [abs(_tangent_turn(a, b)) for a, b in
                 zip(table['end_angle'][:-1], table['start_angle'][1:])]
        corner[2:] = turns
        self._corner = corner
        self._turn_total = cols['turn_total']
        self._tv_before = np.concatenate(([0.0], np.cumsum(corner + self._turn_total)[:-1]))
        self._tv_before[1] = 0.0
        self._tau0 = np.where(self._kind == SPIRAL, spiral.tangent_angle(self._angle0), 0.0)
        self.length = float(self._s_end[-1])
        self.kinds = self._kind[1:].astype(np.uint8)
        self.start = np.array(start, dtype=float)
        self.end = np.array(table['end_point'][-1], dtype=float)
        self.all_lines = bool((self._kind == LINE).all())
        for array in (self._kind, self._origin, self._direction, self._radius, self._angle0,
                      self._rate, self._arc0, self._kappa_max, self._s_start, self._s_end,
                      self._joints, self._origin_s, self._corner, self._turn_total,
                      self._tv_before, self._tau0, self.kinds, self.start, self.end):
            array.setflags(write=False)

    # --- evaluation ---------------------------------------------------------------------------
    @property
    def pieces(self) -> int:
        """Return the number of pieces."""
        return int(self.kinds.size)

    @property
    def piece_lengths(self) -> np.ndarray:
        """Return the length (m) of every piece, (pieces,)."""
        return np.diff(self._s_end[1:], prepend=0.0)

    @property
    def s_max(self) -> float:
        """Return the arc length (m) of the last point, = ``length``."""
        return self.length

    def _check(self, s):
        s = np.asarray(s, dtype=float)
        if s.size:
            hi = float(s.max())
            if math.isnan(hi) or np.isnan(s).any():
                raise ValueError('s must not be NaN')
            if hi > self.length:
                raise ValueError(f's = {hi!r} m is beyond the end of the path '
                                 f'(length {self.length!r} m)')
        return s

    def locate(self, s):
        """Return the internal piece row (0 = the extension) of each s (a joint: the later)."""
        return np.searchsorted(self._joints, s, side='right')

    def evaluate(self, s, row=None):
        """
        Return (rows, points (..., 2), unit tangents (..., 2)) at s (unchecked, any shape).

        ``row``: the internal rows (``locate``) if known. The tangent is the direction of motion.
        """
        s = np.asarray(s, dtype=float)
        row = self.locate(s) if row is None else row
        if self.all_lines:
            t = s - self._origin_s[row]
            return row, self._origin[row] + t[..., None] * self._direction[row], \
                self._direction[row]
        points = np.empty(s.shape + (2,))
        tangents = np.empty(s.shape + (2,))
        kind = self._kind[row]
        for code, method in ((LINE, self._line_at), (ARC, self._arc_at),
                             (SPIRAL, self._spiral_at)):
            mask = kind == code
            if mask.any():
                points[mask], tangents[mask] = method(row[mask], s[mask])
        return row, points, tangents

    def _line_at(self, row, s):
        t = s - self._origin_s[row]
        return self._origin[row] + t[:, None] * self._direction[row], self._direction[row]

    def _arc_at(self, row, s):
        phi = self._angle0[row] + self._rate[row] * (s - self._s_start[row])
        c, n = np.cos(phi), np.sin(phi)
        r = self._radius[row]
        sign = np.sign(self._rate[row])
        points = self._origin[row] + np.stack((r * c, r * n), axis=-1)
        return points, np.stack((-sign * n, sign * c), axis=-1)

    def theta_at(self, row, s):
        """Return the polar angle theta (rad) at s on spiral rows ``row`` (1-D arrays)."""
        theta = np.empty(s.shape)
        for r in np.unique(row):
            mask = row == r
            arc = self._arc0[r] + self._rate[r] * (s[mask] - self._s_start[r])
            theta[mask] = spiral.unchecked_theta_from_arc_length(
                np.maximum(arc, 0.0), abs(self._radius[r]))
        return theta

    def _spiral_at(self, row, s):
        theta = self.theta_at(row, s)
        b = self._radius[row]
        c, n = np.cos(theta), np.sin(theta)
        points = self._origin[row] + (b * theta)[:, None] * np.stack((c, n), axis=-1)
        inv = np.sign(b) * self._rate[row] / np.sqrt(1.0 + theta * theta)
        return points, (inv[:, None] * np.stack((c - theta * n, n + theta * c), axis=-1))

    def position(self, s) -> np.ndarray:
        """Return the point (m) at s, shape s.shape + (2,)."""
        return self.evaluate(self._check(s))[1]

    def tangent(self, s) -> np.ndarray:
        """Return the unit vector of the direction of motion at s, shape s.shape + (2,)."""
        return self.evaluate(self._check(s))[2]

    def piece_index(self, s) -> np.ndarray:
        """Return the index (uint32) of the piece s is on; a joint belongs to the later one."""
        return np.maximum(self.locate(self._check(s)).astype(np.int64) - 1, 0).astype(np.uint32)

    def turning(self, s) -> np.ndarray:
        """
        Return the total absolute change of direction, in rad, over (-inf, s), corners included.

        A corner at s itself is not counted (it is counted just after s).
        """
        s = self._check(s)
        row = np.searchsorted(self._joints, s, side='left')
        within = np.zeros(s.shape)
        arc = self._kind[row] == ARC
        within[arc] = np.abs(self._rate[row[arc]]) * (s[arc] - self._s_start[row[arc]])
        spi = self._kind[row] == SPIRAL
        if spi.any():
            theta = self.theta_at(row[spi], s[spi])
            within[spi] = np.abs(spiral.tangent_angle(theta) - self._tau0[row[spi]])
        return self._tv_before[row] + self._corner[row] + within


_BUILD = object()


def _polyline_rows(xy):
    """Return the tables (as ``_rows_table``) of the polyline through xy (N, 2), vectorised."""
    delta = np.diff(xy, axis=0)
    length = np.hypot(delta[:, 0], delta[:, 1])
    angle = np.arctan2(delta[:, 1], delta[:, 0])
    n = length.size
    zeros = np.zeros(n)
    return {'kind': np.zeros(n, dtype=np.int8), 'origin': xy[:-1], 'direction':
            delta / length[:, None], 'radius': zeros, 'angle0': zeros, 'rate': zeros,
            'arc0': zeros, 'kappa_max': zeros, 'turn_total': zeros, 'length': length,
            'start_angle': angle, 'end_angle': angle, 'start_point': xy[:-1],
            'end_point': xy[1:]}


def _rows_table(rows):
    names = ('kind', 'origin', 'direction', 'radius', 'angle0', 'rate', 'arc0', 'kappa_max',
             'turn_total', 'length', 'start_angle', 'end_angle', 'start_point', 'end_point')
    table = {name: np.array([getattr(row, name) for row in rows]) for name in names}
    table['kind'] = table['kind'].astype(np.int8)
    return table


def _check_length(table, max_length):
    length = float(np.sum(table['length']))
    if not length <= max_length:
        raise ValueError(f'the path is {length:.6g} m long, longer than the cap of '
                         f'{max_length:g} m')
