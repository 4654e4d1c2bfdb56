"""
The source paper's numbers: parsed from its text, and compared with ours.

The paper's text (../shared/paper beside the workspace, or $DRAGON_PAPER_TEXT) is the reference
for the parser and the fixture tests/data/paper_tables.json; the tests that need it skip when
it is absent.  Our side is checked against an independent mpmath computation: the chain placed
handle by handle on r = b theta by chord-length roots (30 digits), speeds from the rigid-link
relation v_k+1 (d . T_k+1) = v_k (d . T_k).  The docs page is regenerated and compared.
"""

import json
import math
import os
from pathlib import Path
import re

from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in
from dragon_report import paper_methods, paper_tables_check, paper_values
from dragon_report.paper_comparison import compute
from dragon_report.paper_markdown import doc_text
import mpmath
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / 'tests' / 'data' / 'paper_tables.json'
DOC = ROOT / 'docs' / 'paper_comparison.md'
DPS = 30
with mpmath.workdps(DPS):
    B = mpmath.mpf('0.55') / (2 * mpmath.pi)
    THETA0 = 32 * mpmath.pi
HANDLES = (0, 1, 51, 101, 151, 201, 223)
TIMES = (0, 60, 120, 180, 240, 300)


@pytest.fixture(scope='module', autouse=True)
def precision():
    """Run this module's mpmath at DPS digits, restoring the precision afterwards."""
    with mpmath.workdps(DPS):
        yield


def paper_text():
    """Return the paper's text, or skip when this machine does not have it."""
    env = os.environ.get('DRAGON_PAPER_TEXT')
    candidates = [Path(env)] if env else sorted((ROOT.parent / 'shared' / 'paper').glob(
        '000_*.txt')) + sorted((ROOT.parents[1] / 'shared' / 'paper').glob('000_*.txt'))
    for path in candidates:
        if path.is_file():
            return path.read_text(encoding='utf-8')
    pytest.skip('the source paper text is not on this machine (set DRAGON_PAPER_TEXT)')


# --- the paper's numbers ---------------------------------------------------------------


def test_parsed_tables_are_the_fixture_and_the_module_data():
    text = paper_text()
    parsed = paper_values.parse_tables(text)
    assert sorted(parsed) == [1, 2, 3]
    assert paper_values.tables_json(parsed) == FIXTURE.read_text(encoding='utf-8')
    assert parsed == paper_values.tables()


def test_module_tables_equal_the_fixture_without_the_text():
    assert paper_values.tables_json(paper_values.tables()) == FIXTURE.read_text(
        encoding='utf-8')
    fixture = json.loads(FIXTURE.read_text(encoding='utf-8'))
    assert [len(fixture[n]['rows']) for n in '123'] == [11, 7, 5]
    assert all(len(cells) == 6 for _, cells in fixture['1']['rows'] + fixture['2']['rows'])


def test_every_fixture_cell_is_located_in_its_table_in_the_text():
    text = paper_text()
    fixture = json.loads(FIXTURE.read_text(encoding='utf-8'))
    for number, table in fixture.items():
        start = text.index('Table %s. %s' % (number, table['title']))
        end = text.find('Table %d.' % (int(number) + 1), start)
        body = text[start:end if end > 0 else len(text)]
        for label, cells in table['rows']:
            # whitespace-separated, independent of the parser's tab split
            pattern = r'(?m)^' + re.escape(label) + ''.join(r'\s+' + re.escape(c) for c in cells)
            assert re.search(pattern, body), (number, label)


def _sections(text):
    starts = [text.index(name) for name in paper_values.SECTIONS]
    assert starts == sorted(starts)
    ends = starts[1:] + [len(text)]
    return {name: text[s:e] for name, s, e in zip(paper_values.SECTIONS, starts, ends)}


def test_every_claim_is_printed_in_the_sections_it_names():
    sections = _sections(paper_text())
    for item in paper_values.CLAIMS:
        token = r'(?<![\d.])' + re.escape(item.printed) + r'(?![\d])'
        for name in item.sections:
            assert re.search(token, sections[name]), (item.key, name)
    # the figures the issue quotes
    assert paper_values.claim('coil_in_end_s').value == 413.0
    assert paper_values.claim('min_pitch_m').printed == '0.4529'


# --- an independent chain (mpmath) -------------------------------------------------------


def _arc(theta):
    return B / 2 * (theta * mpmath.sqrt(1 + theta ** 2) + mpmath.asinh(theta))


def _point(theta):
    return mpmath.matrix([B * theta * mpmath.cos(theta), B * theta * mpmath.sin(theta)])


def _tangent(theta):
    """Return the unit direction of motion (theta decreasing) at theta."""
    d = mpmath.matrix([-(mpmath.cos(theta) - theta * mpmath.sin(theta)),
                       -(mpmath.sin(theta) + theta * mpmath.cos(theta))])
    return d / mpmath.norm(d)


def _chain(t, last=223):
    """Return the thetas of handles 0..last at time t (s), head at 1 m/s from 32 pi."""
    target = _arc(THETA0) - t
    theta = mpmath.findroot(lambda th: _arc(th) - target, THETA0 - t / (B * THETA0))
    thetas = [theta]
    for k in range(last):
        link = mpmath.mpf('2.86') if k == 0 else mpmath.mpf('1.65')
        front = _point(thetas[-1])
        thetas.append(mpmath.findroot(
            lambda th: mpmath.norm(_point(th) - front) - link,
            (thetas[-1] + mpmath.mpf('1e-6'), thetas[-1] + mpmath.pi / 2), solver='anderson'))
    return thetas


@pytest.fixture(scope='module')
def reference():
    """Compute positions (14, 6) and exact speeds (7, 6) of the table handles with mpmath."""
    positions, speeds = np.zeros((14, 6)), np.zeros((7, 6))
    for j, t in enumerate(TIMES):
        thetas = _chain(t)
        v = [mpmath.mpf(1)]
        for k in range(223):
            d = _point(thetas[k + 1]) - _point(thetas[k])
            v.append(v[-1] * (d.T * _tangent(thetas[k]))[0] / (d.T * _tangent(thetas[k + 1]))[0])
        for i, k in enumerate(HANDLES):
            x, y = _point(thetas[k])
            positions[2 * i, j], positions[2 * i + 1, j] = float(x), float(y)
            speeds[i, j] = float(v[k])
    return positions, speeds


def test_table1_best_mapping_is_recomputed_from_the_fixture(reference):
    positions, _ = reference
    fixture = json.loads(FIXTURE.read_text(encoding='utf-8'))['1']['rows']
    paper = np.array([[float(c) for c in cells] for _, cells in fixture])
    ours = np.round(positions, 6)
    tol = paper_tables_check.MATCH_TOL_M
    best, explained, exact = [], 0, 0
    for i in range(len(paper)):           # brute force: the best of our 14 rows per row
        counts = [sum(abs(abs(p) - abs(o)) <= tol for p, o in zip(paper[i], ours[j]))
                  for j in range(14)]
        best.append(int(np.argmax(counts)))
        explained += max(counts)
        exact += sum(p == o for p, o in zip(paper[i], ours[best[-1]]))
    assert len(set(best)) == len(best)    # distinct rows: the assignment is this one
    result = paper_tables_check.compare_table1()
    assert result.mapping == tuple(best)
    assert result.explained == explained
    assert int(result.exact.sum()) == exact
    assert np.max(np.abs(result.ours - ours)) <= 1.5e-6
    names = paper_tables_check.our_rows()
    assert names[best[0]] == 'head x'     # 'head y' holds our head x (the example)
    assert result.literal_explained < explained


def test_table2_exact_speeds_and_the_one_second_difference(reference):
    _, speeds = reference
    result = paper_tables_check.compare_table2()
    assert np.max(np.abs(result.exact - speeds)) <= 1e-9
    agree = sum(round(float(v), paper_values.decimals(c)) == float(c)
                for cells, row in zip(result.printed, speeds) for c, v in zip(cells, row))
    assert int(result.agree.sum()) == agree
    # body 1 behind the head: a difference over 1 s of mpmath positions, handle 1 only
    for j, t in enumerate(TIMES[1:], start=1):
        ahead, behind = _chain(t + 0.5, last=1)[1], _chain(t - 0.5, last=1)[1]
        cd = float(mpmath.norm(_point(ahead) - _point(behind)))
        assert abs(result.central[0.5][1, j] - cd) <= 1e-9
        assert abs(result.paper[1, j] - cd) <= 4e-5


# --- the paper's methods on our cores ----------------------------------------------------


def test_nearest_centre_check_against_a_brute_force_nearest():
    geometry = BenchGeometry()
    from dragon_collision.rectangles import bench_rectangles
    from dragon_collision.sat import sat_gap
    for pitch, t in ((0.55, 413.0), (0.30, 0.0)):
        frame = coil_in(pitch=pitch).state(np.array([t])).positions[:, 0]
        rects = bench_rectangles(frame, geometry)
        c = rects.center
        dist = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1])
        idx = np.arange(len(c))
        dist[np.abs(idx[:, None] - idx[None, :]) <= 1] = np.inf
        other = dist.argmin(axis=1)
        gap = sat_gap(rects, rects.take(other))
        want = sorted({(int(min(a, b)), int(max(a, b)))
                       for a, b in zip(idx[gap < 0], other[gap < 0])})
        assert paper_methods.nearest_centre_overlaps(frame, geometry) == want
        if pitch == 0.30:
            assert want                   # the tight spiral overlaps: the check sees it


@pytest.fixture(scope='module')
def comparison():
    return compute(full=True)


def test_docs_page_is_current(comparison):
    assert DOC.read_text(encoding='utf-8') == doc_text(comparison), (
        'regenerate: python -m dragon_report.paper_markdown docs/paper_comparison.md')


def test_the_grid_check_prints_the_first_whole_second_after_the_contact(comparison, reference):
    _, speeds = reference
    time, a, b = comparison.contact
    assert comparison.grid_all.time == math.ceil(time) == 413.0
    assert comparison.grid_all.pairs == ((a, b),)
    assert comparison.grid_nearest.time is None or comparison.grid_nearest.time > 413.0
    # a sampled check accepts every pitch the continuous one does: its threshold is lower
    for lower, upper, _ in comparison.grid_pitch.values():
        assert upper <= comparison.pitch + 1e-6
    assert comparison.end_only < comparison.pitch < paper_values.claim('min_pitch_m').value
    assert abs(comparison.speed['max_deficit'] - (1.0 - speeds[-1, -1])) <= 1e-9
    assert comparison.speed['max_deficit'] > paper_values.claim('speed_deviation_m_s').value


def test_figure_of_table1_is_written(tmp_path):
    from dragon_report.figure_files import _paper_table1
    path = _paper_table1(tmp_path / 'paper_table1.png', BenchGeometry())
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
