"""Contest tables: labels, shapes and values read back from the xlsx and CSV files."""

import csv

from dragon_kinematics.scenarios import coil_in, turnaround
from dragon_report.contest_tables import time_labels, write_motion_tables, write_snapshot_table
import numpy as np
from openpyxl import load_workbook
import pytest


def _read_csv(path):
    with open(path, encoding='utf-8', newline='') as handle:
        return list(csv.reader(handle))


def _sheet_values(sheet):
    return [list(row) for row in sheet.iter_rows(values_only=True)]


@pytest.fixture(scope='module')
def result1(tmp_path_factory):
    folder = tmp_path_factory.mktemp('r1')
    # every row of result1 but every 25th second only: openpyxl needs ~5 s for all 301 columns
    state = coil_in().state(np.arange(0.0, 301.0, 25.0))
    write_motion_tables(state, folder / 'result1.xlsx', folder / 'result1')
    book = load_workbook(folder / 'result1.xlsx', read_only=True)
    cells = {name: _sheet_values(book[name]) for name in book.sheetnames}
    return state, folder, cells


def test_result1_layout(result1):
    state, _, cells = result1
    assert list(cells) == ['位置', '速度']
    pos = cells['位置']
    assert len(pos) == 1 + 448 and all(len(row) == 1 + 13 for row in pos)
    assert pos[0] == [None] + [f'{t} s' for t in range(0, 301, 25)]
    labels = [row[0] for row in pos[1:]]
    assert labels[:4] == ['龙头x (m)', '龙头y (m)', '第1节龙身x (m)', '第1节龙身y (m)']
    assert labels[-6:] == ['第221节龙身x (m)', '第221节龙身y (m)', '龙尾x (m)', '龙尾y (m)',
                           '龙尾（后）x (m)', '龙尾（后）y (m)']
    speed = cells['速度']
    assert len(speed) == 1 + 224
    assert [row[0] for row in speed[1:3]] == ['龙头 (m/s)', '第1节龙身  (m/s)']
    assert [row[0] for row in speed[-3:]] == ['第221节龙身  (m/s)', '龙尾  (m/s)',
                                              '龙尾（后） (m/s)']
    # values: rounded to 6 decimals, handle k's x in row 2k+1 (0-based rows after header)
    assert pos[1][1] == 8.8 and pos[2][1] == 0.0
    for k, col in ((1, 1), (100, 5), (223, 13)):
        assert pos[1 + 2 * k][col] == round(float(state.positions[k, col - 1, 0]), 6)
        assert pos[2 + 2 * k][col] == round(float(state.positions[k, col - 1, 1]), 6)
        assert speed[1 + k][col] == round(float(state.speeds[k, col - 1]), 6)


def test_result1_csv_matches_xlsx(result1):
    _, folder, sheets = result1
    for name in ('位置', '速度'):
        rows = _read_csv(folder / f'result1_{name}.csv')
        cells = sheets[name]
        assert len(rows) == len(cells)
        assert rows[0][0] == '' and rows[0][1:] == cells[0][1:]
        for got, want in zip(rows[1:], cells[1:]):
            assert got[0] == want[0]
            assert np.allclose([float(v) for v in got[1:]], want[1:], rtol=0, atol=0)


def test_full_contest_time_labels():
    assert time_labels(np.arange(0.0, 301.0)) == [f'{t} s' for t in range(301)]
    assert time_labels(np.arange(-100.0, 101.0))[:2] == ['-100 s', '-99 s']
    assert time_labels(np.arange(-100.0, 101.0))[-1] == '100 s'


def test_result4_time_labels(tmp_path):
    state = turnaround().state(np.array([-100.0, -1.0, 0.0, 1.0, 100.0]))
    write_motion_tables(state, tmp_path / 'result4.xlsx', tmp_path / 'result4')
    header = _sheet_values(load_workbook(tmp_path / 'result4.xlsx', read_only=True)['位置'])[0]
    assert header == [None, '-100 s', '-1 s', '0 s', '1 s', '100 s']


def test_snapshot_table(tmp_path):
    state = coil_in().state(np.array([300.0]))
    write_snapshot_table(state, tmp_path / 'result2.xlsx', tmp_path / 'result2.csv')
    rows = _sheet_values(load_workbook(tmp_path / 'result2.xlsx', read_only=True).active)
    assert rows[0] == [None, '横坐标x (m)', '纵坐标y (m)', '速度 (m/s)']
    assert [r[0] for r in rows[1:3]] == ['龙头', '第1节龙身']
    assert [r[0] for r in rows[-3:]] == ['第221节龙身', '龙尾', '龙尾（后）']
    assert len(rows) == 225
    assert rows[2][1:] == [round(float(v), 6) for v in (*state.positions[1, 0],
                                                        state.speeds[1, 0])]
    assert _read_csv(tmp_path / 'result2.csv')[1][0] == '龙头'


def test_bad_tables_raise(tmp_path):
    state = coil_in().state(np.array([0.5]))
    with pytest.raises(ValueError, match='integer'):
        write_motion_tables(state, tmp_path / 'x.xlsx', tmp_path / 'x')
    two = coil_in().state(np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match='one time'):
        write_snapshot_table(two, tmp_path / 'y.xlsx', tmp_path / 'y.csv')


def _cells_and_types(path, kind='python'):
    """Sheets as rows of (type, value): the Python type openpyxl reads, or the xlsx cell type."""
    book = load_workbook(path, read_only=True)
    if kind == 'python':
        out = {name: [[(type(v), v) for v in row]
                      for row in book[name].iter_rows(values_only=True)]
               for name in book.sheetnames}
    else:   # 'n' numeric, 's' string, None empty; 1.0 == 1
        out = {name: [[(c.data_type if c.value is not None else None, c.value) for c in row]
                      for row in book[name].iter_rows()]
               for name in book.sheetnames}
    book.close()
    return out


#: How each fast engine is compared with openpyxl: rustpy-xlsxwriter writes integral numbers
#: as '1.0' (read back as float), so its numbers are compared as xlsx numeric cells.
KIND = {'xlsxwriter': 'python', 'rustpy_xlsxwriter': 'xlsx'}


@pytest.mark.parametrize('scenario, times', [
    (coil_in, np.arange(0.0, 301.0, 50.0)), (turnaround, np.arange(-100.0, 101.0, 40.0))])
@pytest.mark.parametrize('fast', ['rustpy_xlsxwriter', 'xlsxwriter'])
def test_fast_tables_equal_the_openpyxl_ones_cell_by_cell(tmp_path, scenario, times, fast):
    """The fast writers against the former openpyxl write-only path: values and types."""
    state = scenario().state(times)
    for engine in (fast, 'openpyxl'):
        write_motion_tables(state, tmp_path / f'{engine}.xlsx', tmp_path / engine, engine=engine)
    new, old = (_cells_and_types(tmp_path / f'{e}.xlsx', KIND[fast])
                for e in (fast, 'openpyxl'))
    assert list(new) == list(old) == ['位置', '速度']
    assert new == old
    # -0.0 never reaches a cell, and every number is the 6-decimal rounding of the state.
    pos = new['位置']
    for k in (0, 1, 223):
        for i in range(len(times)):
            for axis in range(2):
                cell = pos[1 + 2 * k + axis][1 + i][1]
                assert cell == round(float(state.positions[k, i, axis]), 6)
                assert str(cell) != '-0.0'
    # The CSV (formatted in memory, one write) holds the same cells as the workbook.
    for sheet in ('位置', '速度'):
        rows = _read_csv(tmp_path / f'{fast}_{sheet}.csv')
        cells = [[v for _, v in row] for row in new[sheet]]
        assert rows[0] == [''] + cells[0][1:]
        assert [r[0] for r in rows[1:]] == [c[0] for c in cells[1:]]
        assert [[float(v) for v in r[1:]] for r in rows[1:]] == [c[1:] for c in cells[1:]]


@pytest.mark.parametrize('fast', ['rustpy_xlsxwriter', 'xlsxwriter'])
def test_snapshot_engines_agree(tmp_path, fast):
    state = coil_in().state(np.array([123.0]))
    for engine in (fast, 'openpyxl'):
        write_snapshot_table(state, tmp_path / f'{engine}.xlsx', tmp_path / f'{engine}.csv',
                             engine=engine)
    assert (_cells_and_types(tmp_path / f'{fast}.xlsx', KIND[fast])
            == _cells_and_types(tmp_path / 'openpyxl.xlsx', KIND[fast]))


def test_unknown_engine_is_refused(tmp_path):
    with pytest.raises(ValueError, match='engine'):
        write_motion_tables(coil_in().state(np.array([0.0])), tmp_path / 'x.xlsx',
                            tmp_path / 'x', engine='pandas')


def test_rounding_is_pythons_correct_rounding():
    """The vectorised rounding against ``round(v, 6)``, ties and near-ties included."""
    from dragon_report.contest_tables import _rounded_array
    rng = np.random.default_rng(12)
    ties = (np.arange(-2000, 2000) + 0.5) * 1e-6 * rng.integers(1, 10 ** 5, 4000)
    values = np.concatenate([rng.uniform(-20.0, 20.0, 20000), ties, np.nextafter(ties, 0.0),
                             np.nextafter(ties, 1.0), [-0.0, -1e-9, 1e17, -3.5e-7]])
    expected = [round(v, 6) + 0.0 for v in values.tolist()]
    got = _rounded_array(values[None, :]).tolist()[0]
    assert got == expected
    assert all(str(v) != '-0.0' for v in got)


def _csv_writer_bytes(header, labels, matrix):
    """Return the CSV as the csv module writes it: floats by repr, '' for A1, CRLF."""
    import io
    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerow([''] + list(header))
    for label, row in zip(labels, matrix):
        writer.writerow([label] + [round(float(v), 6) + 0.0 for v in row])
    return text.getvalue().encode('utf-8')


@pytest.mark.parametrize('case', ['random', 'edges', 'outside'])
def test_csv_bytes_are_the_csv_modules(tmp_path, case):
    """The numpy-formatted CSV against csv.writer over round(v, 6), byte for byte."""
    from dragon_report.contest_tables import _number_bytes, _rounded_array, _write_csv
    rng = np.random.default_rng(7)
    if case == 'random':
        matrix = rng.uniform(-30.0, 30.0, (40, 25)) * 10.0 ** rng.integers(-3, 3, (40, 25))
        matrix[np.abs(matrix) < 1e-4] = 0.0
    elif case == 'edges':    # zero, integral, 1e-4, one-digit and six-digit fractions, 1e9-
        matrix = np.array([[0.0, -0.0, 1.0, -2.0, 1e-4, -1e-4, 0.5, 0.000105, 123456.789012],
                           [999999999.999999, -0.1, 10.0, 100.25, 7.000001, -1e-7, 3.0000004,
                            1e8, 0.00012]])
    else:   # below 1e-4 (repr writes 5e-05) and beyond 1e9: csv.writer's rows, not row 1
        matrix = np.array([[5e-05, 1.0], [0.25, 2.0], [2.5e9, -3e-05], [1e300, -7.5]])
    labels = ['龙头x (m)', 'a,b "quoted"'] + [f'r{k}' for k in range(len(matrix) - 2)]
    header = [f'{k} s' for k in range(matrix.shape[1])]
    # numpy's layout but for the rows csv.writer writes (values outside its range)
    laid = [row is not None for row in _number_bytes(_rounded_array(matrix))]
    assert laid == ([False, True, False, False] if case == 'outside' else [True] * len(matrix))
    _write_csv(tmp_path / 'x.csv', header, labels[:len(matrix)], _rounded_array(matrix))
    assert (tmp_path / 'x.csv').read_bytes() == _csv_writer_bytes(header, labels, matrix)


def test_result_csvs_are_the_csv_modules(result1):
    state, folder, _ = result1
    header = time_labels(state.times)
    from dragon_report.contest_tables import position_labels, speed_labels
    positions = state.positions.transpose(0, 2, 1).reshape(-1, len(header))
    assert (folder / 'result1_位置.csv').read_bytes() == _csv_writer_bytes(
        header, position_labels(224), positions)
    assert (folder / 'result1_速度.csv').read_bytes() == _csv_writer_bytes(
        header, speed_labels(224), state.speeds)
