"""
The pieces of a path: lines, circular arcs and Archimedean spirals, and their row tables.

Specs are public from ``route``. Lengths m, angles rad. Design notes: docs/kinematics.md#pieces
"""

from collections.abc import Mapping
from dataclasses import dataclass
import math

import numpy as np

from . import spiral
from .arguments import real
from .inputs import ARC_RADIUS, ARC_START_ANGLE, LINE_LENGTH, PATH_COORDINATE, SPIRAL_PITCH
from .inputs import SPIRAL_THETA

__all__ = []

LINE, ARC, SPIRAL = 0, 1, 2
_KIND_NAMES = {LINE: 'LINE', ARC: 'ARC', SPIRAL: 'SPIRAL'}
#: Largest gap (m) allowed between the end of a piece and the start of the next.
JOINT_TOL = 1e-6
#: The columns of a route's row tables (``piece_rows``, ``polyline_rows``): each one's meaning
#: is in docs/kinematics.md#pieces.
COLUMNS = ('kind', 'cx', 'cy', 'rho0', 'rho1', 'alpha0', 'omega', 'p_lo', 'p_hi', 'sign',
           'length', 'p_ref', 'arc_ref', 'ref_at_end', 'kappa_max', 'turn_total',
           'start_point', 'end_point', 'start_angle', 'end_angle')


@dataclass(frozen=True)
class LineSpec:
    """
    A line piece from ``start`` to ``end``.

    >>> piece_rows([LineSpec((0.0, 0.0), (3.0, 4.0))])['length'].tolist()   # 3, 4, 5
    [5.0]

    Parameters
    ----------
    start, end : tuple of float
        The ends (x, y), m.

    """

    start: tuple
    end: tuple
    kind = LINE


@dataclass(frozen=True)
class ArcSpec:
    """
    An arc piece about ``center``.

    Parameters
    ----------
    center : tuple of float
        (x, y), m.
    radius : float
        m.
    start_angle, sweep_angle : float
        The start's polar angle (rad) about the centre; the signed angle swept (ccw > 0).

    """

    center: tuple
    radius: float
    start_angle: float
    sweep_angle: float
    kind = ARC


@dataclass(frozen=True)
class SpiralSpec:
    """
    A spiral piece r = pitch / (2 pi) theta about ``center``.

    Parameters
    ----------
    center : tuple of float
        (x, y), m.
    pitch : float
        m; negative: the spiral's point reflection through its centre.
    theta_start, theta_end : float
        Polar angles (rad) of the ends; theta_end < theta_start runs inward (clockwise).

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
    Return the spec ``obj`` describes (a spec, dict or ``dragon_msgs/msg/PathPiece``), checked.

    ValueError for a missing field, an unknown kind or a value out of range, naming the field.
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


def _line_row(start, end):
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    delta = end - start
    angle = math.atan2(delta[1], delta[0])
    return {'kind': LINE, 'cx': start[0], 'cy': start[1], 'rho0': 0.0, 'rho1': 1.0,
            'alpha0': angle, 'omega': 0.0, 'p_lo': 0.0, 'p_hi': float(np.hypot(*delta)),
            'sign': 1.0, 'length': float(np.hypot(*delta)), 'p_ref': 0.0, 'arc_ref': 0.0,
            'ref_at_end': False, 'kappa_max': 0.0, 'turn_total': 0.0, 'start_point': start,
            'end_point': end, 'start_angle': angle, 'end_angle': angle}


def _arc_row(spec):
    centre = np.asarray(spec.center, dtype=float)
    sign = 1.0 if spec.sweep_angle > 0.0 else -1.0
    length = spec.radius * abs(spec.sweep_angle)
    end = spec.start_angle + spec.sweep_angle
    return {'kind': ARC, 'cx': centre[0], 'cy': centre[1], 'rho0': float(spec.radius),
            'rho1': 0.0, 'alpha0': float(spec.start_angle), 'omega': sign / spec.radius,
            'p_lo': 0.0, 'p_hi': length, 'sign': 1.0, 'length': length, 'p_ref': 0.0,
            'arc_ref': 0.0,
            'ref_at_end': False, 'kappa_max': 1.0 / spec.radius,
            'turn_total': abs(spec.sweep_angle),
            'start_point': centre + spec.radius * _unit(spec.start_angle),
            'end_point': centre + spec.radius * _unit(end),
            'start_angle': spec.start_angle + sign * 0.5 * math.pi,
            'end_angle': end + sign * 0.5 * math.pi}


def _spiral_end(centre, b, theta, flip):
    """Return (point, tangent angle) at a finite theta, or (None, 0.0) at infinity."""
    if not math.isfinite(theta):
        return None, 0.0
    return centre + b * theta * _unit(theta), float(spiral.tangent_angle(theta)) + flip


def _spiral_row(spec):
    centre = np.asarray(spec.center, dtype=float)
    b = spec.pitch / (2.0 * math.pi)
    ts, te = float(spec.theta_start), float(spec.theta_end)
    sign = 1.0 if te > ts else -1.0
    ref_at_end = not math.isfinite(ts)
    arc_s = float(spiral.unchecked_arc_length(ts, abs(b)))
    arc_e = float(spiral.unchecked_arc_length(te, abs(b)))
    # The direction of motion is dX/dp for p growing along it, flipped where p falls.
    flip = 0.0 if b * sign > 0.0 else math.pi
    start, start_angle = _spiral_end(centre, b, ts, flip)
    end, end_angle = _spiral_end(centre, b, te, flip)
    turn = abs(float(spiral.tangent_angle(te) - spiral.tangent_angle(ts)))
    return {'kind': SPIRAL, 'cx': centre[0], 'cy': centre[1], 'rho0': 0.0, 'rho1': b,
            'alpha0': 0.0, 'omega': 1.0, 'p_lo': min(ts, te), 'p_hi': max(ts, te),
            'sign': sign, 'length': abs(arc_e - arc_s), 'p_ref': te if ref_at_end else ts,
            'arc_ref': arc_e if ref_at_end else arc_s, 'ref_at_end': ref_at_end,
            'kappa_max': float(spiral.curvature(min(ts, te), abs(b))), 'turn_total': turn,
            'start_point': start, 'end_point': end, 'start_angle': start_angle,
            'end_angle': end_angle}


def _check_ends(rows):
    """Only the first piece may come from infinity and only the last go to it."""
    for i, row in enumerate(rows):
        if (row['start_point'] is None and i > 0) or (row['end_point'] is None
                                                      and i < len(rows) - 1):
            raise ValueError(f'piece {i}: only the first piece may start and only the last '
                             'end at infinity')


def _join(rows):
    """Check that pieces join within JOINT_TOL (ValueError), then move line ends onto them."""
    for i in range(1, len(rows)):
        gap = float(np.hypot(*(rows[i - 1]['end_point'] - rows[i]['start_point'])))
        if not gap <= JOINT_TOL:
            raise ValueError(f'pieces {i - 1} and {i} do not join: the gap is {gap:.3g} m '
                             f'(at most {JOINT_TOL:g} m)')
    for i, row in enumerate(rows):
        if row['kind'] != LINE:
            continue
        start = rows[i - 1]['end_point'] if i > 0 else row['start_point']
        end = row['end_point']
        if i + 1 < len(rows) and rows[i + 1]['kind'] != LINE:
            end = rows[i + 1]['start_point']
        if np.array_equal(start, row['start_point']) and np.array_equal(end, row['end_point']):
            continue
        if not np.hypot(*(end - start)) > 0.0:
            raise ValueError(f'piece {i}: the LINE vanishes once joined to its neighbours')
        rows[i] = _line_row(start, end)


def piece_rows(specs):
    """Return the row tables (``COLUMNS``) of trusted specs joined end to end; ValueError."""
    rows = []
    for spec in specs:
        make = {LINE: lambda s: _line_row(s.start, s.end), ARC: _arc_row,
                SPIRAL: _spiral_row}[spec.kind]
        rows.append(make(spec))
    _check_ends(rows)
    _join(rows)
    nan2 = np.full(2, np.nan)
    table = {}
    for name in COLUMNS:
        values = [row[name] if row[name] is not None else nan2 for row in rows]
        table[name] = np.array(values)
    table['kind'] = table['kind'].astype(np.int8)
    table['ref_at_end'] = table['ref_at_end'].astype(bool)
    return table


def polyline_rows(xy):
    """Return the row tables (as ``piece_rows``) of the polyline through xy (N, 2), vectorised."""
    delta = np.diff(xy, axis=0)
    length = np.hypot(delta[:, 0], delta[:, 1])
    angle = np.arctan2(delta[:, 1], delta[:, 0])
    n = length.size
    zeros, ones = np.zeros(n), np.ones(n)
    return {'kind': np.zeros(n, dtype=np.int8), 'cx': xy[:-1, 0], 'cy': xy[:-1, 1],
            'rho0': zeros, 'rho1': ones, 'alpha0': angle, 'omega': zeros, 'p_lo': zeros,
            'p_hi': length, 'sign': ones, 'length': length, 'p_ref': zeros, 'arc_ref': zeros,
            'ref_at_end': np.zeros(n, dtype=bool), 'kappa_max': zeros, 'turn_total': zeros,
            'start_point': xy[:-1], 'end_point': xy[1:], 'start_angle': angle,
            'end_angle': angle}


def spiral_parts(kinds, spiral_rows, r):
    """Return [(where, k)]: the entries of rows ``r`` on spiral rows k (docs/kinematics.md)."""
    if isinstance(r, int):
        return [(Ellipsis, r)] if kinds[r] == SPIRAL else []
    spirals = kinds[r] == SPIRAL
    if not spirals.any():
        return []
    if spiral_rows.size <= 8:
        return [(r == k, int(k)) for k in spiral_rows]
    return [(spirals, r[spirals])]
