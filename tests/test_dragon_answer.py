"""
dragon_answer as a process: each question's printed answer against independent values.

The references are computed here or validated independently elsewhere in the suite, never
taken from this code's output: Q1 the head by a 40-digit mpmath inverse arc length; Q2 the
40-digit mpmath root of the head bench's corner-to-edge distance, 412.473837682114707 s
(src/dragon_collision/test/test_coil_in_limit.py); Q3 the threshold found by brentq on an
independent chain with shapely rectangles, 0.4503374 m (test_pitch_search.py); Q4 the S-curve
length from the closed form R * phi computed here; Q5 1.246266 m/s from the mpmath chain of
test_head_speed.py.  Usage errors exit with 2, existing files are kept without --overwrite.
"""

import math
import re
import subprocess

from graph_helpers import executable
import mpmath
import numpy as np
from openpyxl import load_workbook
import pytest

COIL_IN_LIMIT_S = 412.473837682114707
MIN_PITCH_M = 0.4503374
MAX_HEAD_SPEED_M_S = 1.246266


def run(*args, timeout=600.0):
    return subprocess.run([executable('dragon_report', 'dragon_answer'), *args],
                          capture_output=True, text=True, timeout=timeout)


def number(pattern, text):
    match = re.search(pattern, text)
    assert match, 'no %r in %r' % (pattern, text)
    return [float(g) for g in match.groups()]


def head_at(t, pitch=0.55):
    """Head front handle (x, y) after t s at 1 m/s from theta = 32 pi (mpmath, 40 digits)."""
    with mpmath.workdps(40):
        b = mpmath.mpf(pitch) / (2 * mpmath.pi)

        def arc(th):
            return b / 2 * (th * mpmath.sqrt(1 + th ** 2) + mpmath.asinh(th))
        theta0 = 32 * mpmath.pi
        theta = mpmath.findroot(lambda th: arc(th) - (arc(theta0) - t),
                                theta0 - t / (b * theta0))
        return float(b * theta * mpmath.cos(theta)), float(b * theta * mpmath.sin(theta))


def s_curve_length(pitch=1.7, radius=4.5):
    """Return the closed form R * phi, R = -|A|^2 / (A . N), from the entry geometry."""
    b = pitch / (2 * math.pi)
    theta = radius / b
    a = radius * np.array([math.cos(theta), math.sin(theta)])
    d = np.array([math.cos(theta) - theta * math.sin(theta),
                  math.sin(theta) + theta * math.cos(theta)])
    t = -d / np.linalg.norm(d)
    n = np.array([t[1], -t[0]])
    r = -(a @ a) / (a @ n)
    c1, c2 = a + r / 2 * n, -a - r / 2 * n
    w = (c2 - c1) / np.linalg.norm(c2 - c1)
    return r * math.acos(float(np.clip(-n @ w, -1.0, 1.0)))


def arcs_turnaround(ratios, pitch=1.7, radius=4.5):
    """Return (length, radii) of the turnaround of len(ratios) + 1 arcs, solved independently.

    The arcs' radii are ``ratios + (1,)`` times r; the first n - 1 share a clockwise sweep s,
    the last turns back by s, and the end must be the entry point reflected through the
    centre (the coil-out's entry).  mpmath solves the two closure equations for (r, s).
    """
    b = pitch / (2 * math.pi)
    theta = radius / b
    ax, ay = radius * math.cos(theta), radius * math.sin(theta)
    heading = math.atan2(-(math.sin(theta) + theta * math.cos(theta)),
                         -(math.cos(theta) - theta * math.sin(theta)))   # coiling in
    count = len(ratios) + 1
    weights = [-1.0 / (count - 1)] * (count - 1) + [1.0]
    factors = list(ratios) + [1.0]

    def miss(r, s):
        x, y, h = mpmath.mpf(ax), mpmath.mpf(ay), mpmath.mpf(heading)
        for factor, weight in zip(factors, weights):
            sweep = weight * s
            curvature = mpmath.sign(sweep) / (factor * r)
            x += (mpmath.sin(h + sweep) - mpmath.sin(h)) / curvature
            y -= (mpmath.cos(h + sweep) - mpmath.cos(h)) / curvature
            h += sweep
        return x + ax, y + ay

    with mpmath.workdps(30):
        r, s = mpmath.findroot(miss, (1.0, 3.0))
    radii = [float(f * r) for f in factors]
    return sum(R * abs(w) * float(s) for R, w in zip(radii, weights)), radii


@pytest.fixture(scope='module')
def answered(tmp_path_factory):
    out = tmp_path_factory.mktemp('answers')
    done = run('all', '--out', str(out))
    assert done.returncode == 0, done.stderr
    return out, done.stdout


def test_q1_head_and_result1(answered):
    out, text = answered
    x, y = number(r'q1: .* head at t = 300 s: \((\S+), (\S+)\) m', text)
    ref = head_at(300)
    assert abs(x - ref[0]) <= 5.1e-7 and abs(y - ref[1]) <= 5.1e-7
    book = load_workbook(out / 'result1.xlsx', read_only=True)
    rows = [list(r) for r in book['位置'].iter_rows(values_only=True)]
    assert book.sheetnames == ['位置', '速度'] and len(rows) == 1 + 448
    assert rows[0][1] == '0 s' and rows[0][-1] == '300 s' and rows[1][0] == '龙头x (m)'
    assert abs(rows[1][-1] - ref[0]) <= 5.1e-7 and abs(rows[2][-1] - ref[1]) <= 5.1e-7
    book.close()
    assert (out / 'result1_位置.csv').stat().st_size > 0
    assert (out / 'result1_速度.csv').stat().st_size > 0


def test_q2_coil_in_limit_and_result2(answered):
    out, text = answered
    t, a, b = number(r'q2: coil-in limit (\S+) s: benches (\d+) and (\d+)', text)
    assert abs(t - COIL_IN_LIMIT_S) <= 5e-7 and (a, b) == (0, 8)
    book = load_workbook(out / 'result2.xlsx', read_only=True)
    rows = [list(r) for r in book.worksheets[0].iter_rows(values_only=True)]
    book.close()
    ref = head_at(mpmath.mpf(COIL_IN_LIMIT_S))
    assert rows[1][0] == '龙头' and len(rows) == 1 + 224
    assert abs(rows[1][1] - ref[0]) <= 5.1e-7 and abs(rows[1][2] - ref[1]) <= 5.1e-7


def test_q3_minimal_pitch(answered):
    _, text = answered
    pitch, upper, lower = number(r'q3: minimal pitch (\S+) m .*contact-free at (\S+) m, '
                                 r'contact at (\S+) m', text)
    assert '%.6f' % pitch == '%.6f' % MIN_PITCH_M
    assert lower < MIN_PITCH_M + 1e-7 and upper > MIN_PITCH_M - 1e-7
    assert 0.0 < upper - lower <= 1e-6


def test_q4_s_curve_and_result4(answered):
    out, text = answered
    length, r1, r2 = number(r'q4: S-curve length (\S+) m \(R1 = (\S+) m, R2 = (\S+) m\)', text)
    assert abs(length - s_curve_length()) <= 1e-6
    assert abs(r1 - 2.0 * r2) <= 2e-6
    book = load_workbook(out / 'result4.xlsx', read_only=True)
    rows = [list(r) for r in book['位置'].iter_rows(values_only=True)]
    book.close()
    assert rows[0][1] == '-100 s' and rows[0][-1] == '100 s' and len(rows[0]) == 1 + 201
    # At t = 0 the head enters the S-curve on the 4.5 m circle of the 1.7 m spiral.
    theta = 4.5 / (1.7 / (2 * math.pi))
    assert abs(rows[1][101] - 4.5 * math.cos(theta)) <= 5.1e-7
    assert abs(rows[2][101] - 4.5 * math.sin(theta)) <= 5.1e-7


def test_q5_max_head_speed(answered):
    _, text = answered
    speed, handle = number(r'q5: maximum head speed (\S+) m/s \(handle (\d+)', text)
    assert abs(speed - MAX_HEAD_SPEED_M_S) <= 1e-6 and handle == 3


@pytest.mark.parametrize('ratios', ['1.5', '2,3'])
def test_q4_plans_the_turnaround_shape_asked_for(tmp_path, ratios):
    done = run('q4', '--out', str(tmp_path), '--radius-ratios', ratios, timeout=120.0)
    assert done.returncode == 0, done.stderr
    asked = tuple(float(v) for v in ratios.split(','))
    length, radii = arcs_turnaround(asked)
    printed = number(r'q4: .*length (\S+) m \(', done.stdout)
    assert abs(printed[0] - length) <= 1e-6
    shown = [float(v) for v in re.findall(r'R\d = (\S+) m', done.stdout)]
    assert np.allclose(shown, radii, atol=1e-6)
    if len(asked) == 1:     # two arcs: any ratio, the same length as the contest's closed form
        assert abs(printed[0] - s_curve_length()) <= 1e-6


@pytest.mark.parametrize('args, reason', [
    (('--radius-ratios', '0'), '--radius-ratios[0]'),
    (('--radius-ratios', '2,x'), 'not a comma-separated list'),
    (('--sweep-weights', '1,-1'), '--sweep-weights needs --radius-ratios'),
    (('--radius-ratios', '2', '--sweep-weights', '1,1'), 'sweep'),
])
def test_a_bad_turnaround_shape_is_refused_with_its_reason(args, reason):
    done = run('q4', *args, timeout=60.0)
    assert done.returncode == 2 and 'Traceback' not in done.stderr
    assert reason in done.stderr, done.stderr


@pytest.mark.parametrize('args', [(), ('q6',), ('q1', '--bogus'), ('all', '--out')])
def test_bad_arguments_print_the_usage_and_exit_2(args):
    done = run(*args, timeout=60.0)
    assert done.returncode == 2
    assert 'usage: dragon_answer' in done.stderr


def test_existing_files_are_kept_without_overwrite(tmp_path):
    (tmp_path / 'result2.csv').write_text('mine', encoding='utf-8')
    done = run('q5', 'q2', '--out', str(tmp_path), timeout=60.0)
    assert done.returncode == 1
    assert 'result2.csv' in done.stderr and '--overwrite' in done.stderr
    assert done.stdout == ''        # refused before computing anything
    assert (tmp_path / 'result2.csv').read_text(encoding='utf-8') == 'mine'
    assert not (tmp_path / 'result2.xlsx').exists()


@pytest.mark.parametrize('where', ['a_file', 'a_file/below'])
def test_an_unusable_out_folder_is_refused_before_computing(tmp_path, where):
    (tmp_path / 'a_file').write_text('mine', encoding='utf-8')
    done = run('q2', '--out', str(tmp_path / where), timeout=60.0)
    assert done.returncode == 1
    assert 'cannot write the contest files into' in done.stderr, done.stderr
    assert 'Traceback' not in done.stderr and done.stdout == ''
    assert (tmp_path / 'a_file').read_text(encoding='utf-8') == 'mine'


def test_a_question_without_files_needs_no_out_folder(tmp_path):
    (tmp_path / 'a_file').write_text('mine', encoding='utf-8')
    done = run('q5', '--out', str(tmp_path / 'a_file'), timeout=60.0)
    assert done.returncode == 0, done.stderr
    assert number(r'q5: maximum head speed ([0-9.]+) m/s', done.stdout) == [MAX_HEAD_SPEED_M_S]


def test_overwrite_replaces_and_one_question_writes_only_its_files(tmp_path):
    (tmp_path / 'result2.csv').write_text('mine', encoding='utf-8')
    done = run('q2', '--out', str(tmp_path), '--overwrite')
    assert done.returncode == 0, done.stderr
    assert (tmp_path / 'result2.csv').read_text(encoding='utf-8').startswith(',横坐标x (m)')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['result2.csv', 'result2.xlsx']
