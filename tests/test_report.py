"""
The pure report (dragon_report): files, contest layouts, and values checked independently.

One reduced report (``ReportConfig.quick()``) is built once for the module into a temporary
folder. Independent references: mpmath (40 digits) for spiral positions (inverse arc length by
root finding, the next handle by a chord-length root), the closed-form S-curve entry point, and
shapely polygons for the touching pair at the coil-in limit. The minimal-pitch search is driven
by a synthetic threshold predicate here (the real one is the planner's, tested there), so the
test checks the report's search plumbing: every method brackets the known threshold.
"""

import csv
import math

from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.dragon import Dragon
from dragon_kinematics.scenarios import coil_in
from dragon_report.report_config import ReportConfig
from dragon_report.run_folder import build_report, new_run_dir
import mpmath
import numpy as np
from openpyxl import load_workbook
import pytest
from shapely.geometry import Polygon

with mpmath.workdps(40):  # the constants keep their 40 digits after the block
    PITCH = mpmath.mpf('0.55')
    B = PITCH / (2 * mpmath.pi)
    THETA0 = 32 * mpmath.pi
THRESHOLD = 0.4321987  # synthetic feasibility threshold (m) for the search plumbing


@pytest.fixture(scope='module', autouse=True)
def _digits():
    """Run this module's mpmath references at 40 digits; the caller's precision comes back."""
    with mpmath.workdps(40):
        yield


def arc_length(theta, b=B):
    """Arc length of r = b theta from 0 to theta (mpmath)."""
    return b / 2 * (theta * mpmath.sqrt(1 + theta ** 2) + mpmath.asinh(theta))


def head_theta(t):
    """Theta of the head front handle after t s at 1 m/s coiling in from 32 pi."""
    target = arc_length(THETA0) - t
    return mpmath.findroot(lambda th: arc_length(th) - target, THETA0 - t / (B * THETA0))


def spiral_point(theta, b=B):
    return (b * theta * mpmath.cos(theta), b * theta * mpmath.sin(theta))


def next_handle_theta(theta_front, link):
    """Theta (> theta_front, outward) of the handle ``link`` m behind, on the same spiral."""
    xf, yf = spiral_point(theta_front)

    def gap(th):
        x, y = spiral_point(th)
        return mpmath.sqrt((x - xf) ** 2 + (y - yf) ** 2) - link
    # The chord subtends less than a quarter turn on these rings: bracket it there.
    return mpmath.findroot(gap, (theta_front + 1e-6, theta_front + mpmath.pi / 2),
                           solver='anderson')


@pytest.fixture(scope='module')
def built(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp('run')
    calls = []

    def predicate(pitch):
        calls.append(pitch)
        return pitch >= THRESHOLD
    answers = build_report(run_dir, ReportConfig.quick(), progress=None,
                           pitch_predicate=predicate)
    return run_dir, answers, calls


def sheet_rows(path, sheet=None):
    book = load_workbook(path, read_only=True)
    ws = book[sheet] if sheet else book.worksheets[0]
    rows = [list(r) for r in ws.iter_rows(values_only=True)]
    book.close()
    return rows


def test_every_artifact_is_written(built):
    run_dir, answers, _ = built
    for name in ('result1.xlsx', 'result1_位置.csv', 'result1_速度.csv', 'result2.xlsx',
                 'result2.csv', 'result4.xlsx', 'result4_位置.csv', 'result4_速度.csv',
                 'summary.md'):
        assert (run_dir / name).stat().st_size > 0, name
    pngs = {p.name for p in (run_dir / 'figures').glob('*.png')}
    assert {'dragon_coil_in.png', 'coil_in_limit.png', 'speeds_coil_in.png',
            'speeds_turnaround.png', 'pitch_search.png', 'ga_convergence.png',
            'turnaround_path.png'} <= pngs
    for png in (run_dir / 'figures').glob('*.png'):
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert answers.failures == {}


def test_result1_layout_and_head_values(built):
    run_dir, _, _ = built
    rows = sheet_rows(run_dir / 'result1.xlsx', '位置')
    assert rows[0] == [None, '0 s', '1 s', '60 s', '300 s']
    assert len(rows) == 1 + 2 * 224
    assert rows[1][0] == '龙头x (m)' and rows[2][0] == '龙头y (m)'
    assert rows[3][0] == '第1节龙身x (m)'
    assert rows[-2][0] == '龙尾（后）x (m)' and rows[-1][0] == '龙尾（后）y (m)'
    # t = 0: the head is exactly at (8.8, 0) = 16 pitches out on the x axis.
    assert rows[1][1] == 8.8 and rows[2][1] == 0.0
    # t = 300 s against the 40-digit inverse arc length.
    x, y = spiral_point(head_theta(300))
    assert abs(rows[1][4] - float(x)) <= 5.1e-7
    assert abs(rows[2][4] - float(y)) <= 5.1e-7
    # Body 1 at t = 0: 2.86 m (head link) behind the head on the spiral.
    theta1 = next_handle_theta(THETA0, mpmath.mpf('2.86'))
    x1, y1 = spiral_point(theta1)
    assert abs(rows[3][1] - float(x1)) <= 5.1e-7
    assert abs(rows[4][1] - float(y1)) <= 5.1e-7
    speeds = sheet_rows(run_dir / 'result1.xlsx', '速度')
    assert speeds[0] == rows[0] and len(speeds) == 1 + 224
    assert speeds[1][0] == '龙头 (m/s)' and speeds[-1][0] == '龙尾（后） (m/s)'
    assert all(v == 1.0 for v in speeds[1][1:])


def test_csv_holds_the_same_cells(built):
    run_dir, _, _ = built
    with open(run_dir / 'result1_位置.csv', encoding='utf-8') as handle:
        cells = list(csv.reader(handle))
    rows = sheet_rows(run_dir / 'result1.xlsx', '位置')
    assert len(cells) == len(rows)
    assert cells[1][0] == rows[1][0] and float(cells[1][4]) == rows[1][4]


def test_result2_is_the_state_at_an_independently_confirmed_contact(built):
    run_dir, answers, _ = built
    rows = sheet_rows(run_dir / 'result2.xlsx')
    assert rows[0] == [None, '横坐标x (m)', '纵坐标y (m)', '速度 (m/s)']
    assert [r[0] for r in rows[1:3]] == ['龙头', '第1节龙身']
    assert [r[0] for r in rows[-3:]] == ['第221节龙身', '龙尾', '龙尾（后）']
    assert len(rows) == 1 + 224
    c = answers.contact
    x, y = spiral_point(head_theta(mpmath.mpf(c.time)))
    assert abs(rows[1][1] - float(x)) <= 5.1e-7 and abs(rows[1][2] - float(y)) <= 5.1e-7
    assert rows[1][3] == 1.0
    # shapely on true-size rectangles: the pair is apart 10 ms before and overlapping 10 ms after.
    scenario = coil_in()
    geometry = BenchGeometry()

    def polygons(t):
        p = scenario.state(np.array([t])).positions[:, 0, :]
        out = []
        for k in (c.bench_a, c.bench_b):
            u = (p[k + 1] - p[k]) / np.linalg.norm(p[k + 1] - p[k])
            v = np.array([-u[1], u[0]])
            front = p[k] - geometry.hole_offset * u
            length = geometry.bench_lengths()[k]
            w = geometry.width / 2
            out.append(Polygon([front + w * v, front + length * u + w * v,
                                front + length * u - w * v, front - w * v]))
        return out
    a, b = polygons(c.time - 0.01)
    assert a.distance(b) > 0.0
    a, b = polygons(c.time + 0.01)
    assert a.intersection(b).area > 0.0
    assert c.bench_b - c.bench_a >= 2


def test_result4_head_enters_the_s_curve_at_t0(built):
    run_dir, _, _ = built
    rows = sheet_rows(run_dir / 'result4.xlsx', '位置')
    assert rows[0] == [None, '-100 s', '0 s', '100 s']
    b = mpmath.mpf('1.7') / (2 * mpmath.pi)
    theta = mpmath.mpf('4.5') / b
    assert abs(rows[1][2] - float(4.5 * mpmath.cos(theta))) <= 5.1e-7
    assert abs(rows[2][2] - float(4.5 * mpmath.sin(theta))) <= 5.1e-7


def test_summary_puts_answers_beside_the_paper(built):
    run_dir, answers, _ = built
    text = (run_dir / 'summary.md').read_text(encoding='utf-8')
    # the source paper's printed values (paper_values, checked against its text)
    assert '| 413 s |' in text and '%.6f s' % answers.contact.time in text
    assert '| 0.4529 m |' in text and '| 13.6206 m |' in text and '| 13.0206 m |' in text
    assert 'could not retrieve' not in text and 'not found' in text
    assert '## Why ours and the paper' in text
    assert '## Against the source paper, number by number' in text
    assert '### Table 1 (positions), cell by cell' in text
    assert '| 龙头 x (m) | 8.800000 |' in text
    assert '-0.000000' not in text


def test_pitch_search_brackets_the_threshold_with_a_shared_cache(built):
    _, answers, calls = built
    config = answers.config
    results = answers.pitch.results
    # The root finder needs the real signed margin: with a yes/no predicate only the
    # threshold searches run.
    assert set(results) == set(config.pitch_methods) - {'illinois'}
    for result in results.values():
        assert result.lower < THRESHOLD <= result.upper
        assert result.upper - result.lower <= config.pitch_tolerance
        assert abs(result.answer - THRESHOLD) <= config.pitch_tolerance / 2
    assert answers.pitch.real_evaluations == len(calls)
    assert len(calls) < sum(r.evaluations for r in results.values())


def test_s_curve_length_does_not_depend_on_the_radius_ratio(built):
    _, answers, _ = built
    lengths = list(answers.turnaround.lengths_by_ratio.values())
    assert max(lengths) - min(lengths) < 1e-9
    # Closed form: R = -|A|^2 / (A . N), length = R * phi, both from the entry geometry.
    b = 1.7 / (2 * math.pi)
    theta = 4.5 / b
    a = 4.5 * np.array([math.cos(theta), math.sin(theta)])
    d = np.array([math.cos(theta) - theta * math.sin(theta),
                  math.sin(theta) + theta * math.cos(theta)])
    t = -d / np.linalg.norm(d)
    n = np.array([t[1], -t[0]])
    r = -(a @ a) / (a @ n)
    c1, c2 = a + r / 2 * n, -a - r / 2 * n   # any split: the touching point direction is fixed
    w = (c2 - c1) / np.linalg.norm(c2 - c1)
    phi = math.acos(float(np.clip(-n @ w, -1.0, 1.0)))
    assert abs(lengths[0] - r * phi) < 1e-9


@pytest.mark.parametrize('change', [
    {'dragon': Dragon(coil_in_pitch=float('nan'))}, {'pitch_bracket': (0.55, 0.30)},
    {'pitch_tolerance': 0.0}, {'ga_population': 1}, {'coil_in_times': ()},
    {'dragon': Dragon(speed_limit=-2.0)}, {'dragon': Dragon(coil_in_pitch=5e-324)},
    {'pitch_bracket': (5e-324, 0.5)}])
def test_bad_configuration_is_refused(change):
    from dataclasses import replace
    with pytest.raises(ValueError):
        replace(ReportConfig.quick(), **change).validate()


def test_new_run_dir_never_reuses_a_folder(tmp_path):
    import datetime
    now = datetime.datetime(2024, 9, 5, 18, 0, 0, tzinfo=datetime.timezone.utc)
    first = new_run_dir(tmp_path, now)
    second = new_run_dir(tmp_path, now)
    assert first.name == '20240905T180000Z' and second.name == '20240905T180000Z_2'
    assert first.is_dir() and second.is_dir()
