"""
The paper's Tables 1 (positions) and 2 (speeds) cell by cell against our result1 values.

Ours: the coil-in of the contest (pitch 0.55 m, head at theta = 32 pi at t = 0, 1 m/s) at the
six times 0, 60, ..., 300 s, for the head, body benches 1, 51, 101, 151, 201 and the tail's
rear handle, rounded to 6 decimals as the contest tables (``contest_tables``) round.

Table 1 prints 11 rows under labels that do not hold what they say ('head y' holds values
near our head x).  ``compare_table1`` finds the assignment of the paper's rows to our 14 rows
(x and y of 7 handles) that explains the most cells, a cell being explained when its magnitude
is within ``MATCH_TOL_M`` of ours (the printed signs disagree with ours in places no
reflection explains, so signs are counted apart).  Table 2 is compared with our exact
rigid-link speeds and with central differences of our exact positions over the step ``dt``,
(|p(t + dt) - p(t - dt)|) / (2 dt).  Units: m, s, m/s.
"""

from dataclasses import dataclass
import math

from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in
import numpy as np
from scipy.optimize import linear_sum_assignment

from . import paper_values

__all__ = ['arc_offset', 'compare_table1', 'compare_table2', 'MATCH_TOL_M', 'our_rows',
           'TABLE_HANDLES', 'TABLE_TIMES_S', 'Table1Comparison', 'Table2Comparison']

TABLE_TIMES_S = (0.0, 60.0, 120.0, 180.0, 240.0, 300.0)
#: (our label, handle index): head front, body benches 1 ... 201 front, tail rear handle.
TABLE_HANDLES = (('head', 0), ('body 1', 1), ('body 51', 51), ('body 101', 101),
                 ('body 151', 151), ('body 201', 201), ('tail (rear)', 223))
#: A printed cell is explained by one of ours when the magnitudes differ by at most this (m):
#: far below the metres between different rows, above the paper's growing chain error.
MATCH_TOL_M = 0.05
#: What each printed Table 1 label says it holds (its literal reading), as our row labels.
LITERAL_ROWS = {'head y (m)': 'head y', 'body x (m)': 'body 1 x', 'body y (m)': 'body 1 y',
                '101st x (m)': 'body 101 x', '101st y (m)': 'body 101 y',
                '151st x (m)': 'body 151 x', '151st y (m)': 'body 151 y',
                '201st x (m)': 'body 201 x', '201st y (m)': 'body 201 y',
                'Tail x (m)': 'tail (rear) x', 'Tail y (m)': 'tail (rear) y'}


def our_rows():
    """Labels of our 14 position rows: '<handle> x', '<handle> y' in table order."""
    return [f'{name} {axis}' for name, _ in TABLE_HANDLES for axis in ('x', 'y')]


def _state(times, geometry):
    return coil_in(pitch=contest.COIL_IN_PITCH_M, head_speed=contest.HEAD_SPEED_M_S,
                   geometry=geometry, theta0=contest.COIL_IN_THETA0_RAD).state(
                       np.asarray(times, dtype=float))


def _round6(values):
    return np.round(np.asarray(values, dtype=float), 6) + 0.0   # + 0.0: no -0.0


@dataclass(frozen=True)
class Table1Comparison:
    """
    Table 1 against ours.

    labels: the paper's 11 row labels; printed: their cells (strings); paper (11, 6) m;
    ours (14, 6) m, rows ``our_rows()``; counts (11, 14): cells explained by each of our rows;
    literal: our row each label names (index); literal_explained: cells explained that way;
    mapping: our row index per paper row (the best assignment); explained: cells it explains;
    exact: (11, 6) bool, equal to the printed 6 decimals (sign included); same_sign: (11, 6)
    bool; radius_offset: {handle: (6,) m}, |paper point| - |our point| for the handles whose x
    and y both appear (head, bodies 1, 101, 151, 201), from magnitudes only; arc_offset: the
    same as arc length along the spiral (m, negative: nearer the head than ours); head_link:
    distance (m) of the paper's head and body-1 points at 0 s (where its signs are ours).
    """

    labels: tuple
    printed: tuple
    paper: np.ndarray
    ours: np.ndarray
    counts: np.ndarray
    literal: tuple
    literal_explained: int
    mapping: tuple
    explained: int
    exact: np.ndarray
    same_sign: np.ndarray
    radius_offset: dict
    arc_offset: dict
    head_link: float

    @property
    def mapped(self):
        """Return our values under the best mapping, (11, 6) m."""
        return self.ours[list(self.mapping)]


def compare_table1(geometry=BenchGeometry(), table=None, tol=MATCH_TOL_M):
    """Compare Table 1 (``paper_values.tables()[1]`` unless given) with ours (docstring)."""
    table = table or paper_values.tables()[1]
    labels = tuple(label for label, _ in table.rows)
    printed = tuple(cells for _, cells in table.rows)
    paper = np.array(table.values(), dtype=float)
    state = _state(TABLE_TIMES_S, geometry)
    handles = [k for _, k in TABLE_HANDLES]
    ours = _round6(state.positions[handles].transpose(0, 2, 1).reshape(2 * len(handles), -1))
    close = np.abs(np.abs(paper)[:, None, :] - np.abs(ours)[None, :, :]) <= tol
    counts = close.sum(axis=2)
    rows, cols = linear_sum_assignment(-counts)
    mapping = tuple(int(c) for _, c in sorted(zip(rows, cols)))
    names = our_rows()
    literal = tuple(names.index(LITERAL_ROWS[label]) for label in labels)
    mapped = ours[list(mapping)]
    exact = np.array([[float(c) == o for c, o in zip(cells, row)]
                      for cells, row in zip(printed, mapped)])
    offsets, arcs, points = {}, {}, {}
    for name, _ in TABLE_HANDLES:
        ix, iy = names.index(name + ' x'), names.index(name + ' y')
        if ix in mapping and iy in mapping:
            px, py = paper[mapping.index(ix)], paper[mapping.index(iy)]
            points[name] = (px[0], py[0])
            offsets[name] = np.hypot(px, py) - np.hypot(ours[ix], ours[iy])
            arcs[name] = arc_offset(offsets[name], np.hypot(ours[ix], ours[iy]))
    return Table1Comparison(
        labels=labels, printed=printed, paper=paper, ours=ours, counts=counts,
        literal=literal, literal_explained=int(sum(counts[i, j] for i, j in enumerate(literal))),
        mapping=mapping, explained=int(counts[rows, cols].sum()), exact=exact,
        same_sign=np.sign(paper) == np.sign(mapped), radius_offset=offsets, arc_offset=arcs,
        head_link=float(np.hypot(*np.subtract(points['head'], points['body 1']))))


@dataclass(frozen=True)
class Table2Comparison:
    """
    Table 2 against ours, rows head, bodies 1 ... 201, tail rear; columns TABLE_TIMES_S.

    printed: cells as printed; paper (7, 6) m/s; exact (7, 6): our rigid-link speeds;
    central: {dt (s): (7, 6) central differences of our exact positions over +-dt};
    agree: (7, 6) bool, exact speed equal to the paper's cell at its printed decimals.
    """

    labels: tuple
    printed: tuple
    paper: np.ndarray
    exact: np.ndarray
    central: dict
    agree: np.ndarray


def compare_table2(geometry=BenchGeometry(), table=None, steps=(1.0, 0.5)):
    """Compare Table 2 with our exact speeds and central differences over ``steps`` (s)."""
    table = table or paper_values.tables()[2]
    printed = tuple(cells for _, cells in table.rows)
    paper = np.array(table.values(), dtype=float)
    times = np.asarray(TABLE_TIMES_S)
    handles = [k for _, k in TABLE_HANDLES]
    exact = _state(times, geometry).speeds[handles]
    central = {}
    for dt in steps:
        ahead = _state(times + dt, geometry).positions[handles]
        behind = _state(times - dt, geometry).positions[handles]   # the spiral goes on outward
        central[float(dt)] = np.linalg.norm(ahead - behind, axis=-1) / (2.0 * dt)
    agree = np.array([[round(float(v), paper_values.decimals(c)) == float(c)
                       for c, v in zip(cells, row)] for cells, row in zip(printed, exact)])
    return Table2Comparison(labels=tuple(label for label, _ in table.rows), printed=printed,
                            paper=paper, exact=exact, central=central, agree=agree)


def arc_offset(radius_offset, radius, pitch=contest.COIL_IN_PITCH_M):
    """Arc length (m) along r = b theta that moves a point by ``radius_offset`` (m) in r."""
    b = pitch / (2.0 * math.pi)
    return np.asarray(radius_offset) * np.hypot(np.asarray(radius), b) / b
