"""
Contest result tables (result1.xlsx, result2.xlsx, result4.xlsx layouts) from a ChainState.

Rows are handles: 龙头 (head front handle), 第1节龙身 ... 第N节龙身 (front handles of the body
benches), 龙尾 (front handle of the tail bench) and 龙尾（后） (its rear handle). Values are
rounded to 6 decimals; cell A1 is empty and labels are in column A, as in the contest template.
Each workbook is also written as UTF-8 CSV files of the same cells.

The workbooks are written by rustpy-xlsxwriter (a Python binding of rust_xlsxwriter, the Rust
port of XlsxWriter by XlsxWriter's author), streamed in constant memory.  Why a compiled
writer: measured in one process, openpyxl's write-only mode, XlsxWriter in constant-memory mode
and pyexcelerate are all pure Python at several microseconds per cell, and XlsxWriter alone
(pre-rounded rows, every string conversion off) is at most 2.3x openpyxl, short of the 5x the
contest tables need; the Rust writer is about 10x.  Its Python binding is young (0.8, MIT, one
maintainer), so ``engine='xlsxwriter'`` (XlsxWriter, constant memory; well kept) stays as the
fallback and ``engine='openpyxl'`` (the former writer) as the reference the tests and
``benchmarks/bench_tables.py`` compare against cell by cell.  The binding takes one dict per
row keyed by the header, so column A's header is '' (read back empty, as in the template).
Every number is a numeric cell as with the other writers; only its text differs for integral
values ('1.0' where they write '1', so openpyxl reads a float 1.0 instead of an int 1).  Each
CSV is formatted in memory and written at once.  The libraries are imported only when a table is
written.
"""

import csv
import io
from pathlib import Path

import numpy as np

POSITION_SHEET = '位置'
SPEED_SHEET = '速度'
SNAPSHOT_COLUMNS = ('横坐标x (m)', '纵坐标y (m)', '速度 (m/s)')


def handle_names(n_handles: int) -> list:
    """Row names of the handles: 龙头, 第1节龙身 ... 第(H-3)节龙身, 龙尾, 龙尾（后）."""
    if n_handles < 3:
        raise ValueError(f'the contest layout needs at least 3 handles, got {n_handles}')
    body = [f'第{k}节龙身' for k in range(1, n_handles - 2)]
    return ['龙头'] + body + ['龙尾', '龙尾（后）']


def position_labels(n_handles: int) -> list:
    """Rows of sheet 位置: '<name>x (m)', '<name>y (m)' per handle."""
    return [f'{name}{axis} (m)' for name in handle_names(n_handles) for axis in ('x', 'y')]


def speed_labels(n_handles: int) -> list:
    """Rows of sheet 速度: 龙头 (m/s), 第k节龙身  (m/s) and 龙尾  (m/s) (two spaces), 龙尾（后） (m/s)."""
    names = handle_names(n_handles)
    labels = ['龙头 (m/s)']
    labels += [f'{name}  (m/s)' for name in names[1:-1]]
    labels.append('龙尾（后） (m/s)')
    return labels


def time_labels(times) -> list:
    """Column labels '<t> s' for integer times t (s); ValueError for non-integer times."""
    times = np.asarray(times, dtype=float).ravel()
    if not np.all(np.isfinite(times)):
        raise ValueError('times must be finite')
    rounded = np.round(times)
    if np.any(np.abs(times - rounded) > 1e-9):
        raise ValueError('the contest tables need integer times')
    return [f'{int(t)} s' for t in rounded]


ENGINES = ('rustpy_xlsxwriter', 'xlsxwriter', 'openpyxl')


def _rounded(matrix):
    """
    Rows of Python floats rounded to 6 decimals (correctly rounded, as ``round``), no '-0.0'.

    rint(x 1e6) / 1e6 is the double nearest to q 1e-6 (an exact integer over an exact power
    of ten, one correctly rounded division), so it equals ``round(x, 6)`` whenever q is the
    right integer; only when x 1e6 is within rounding error of a tie (or too large for the
    product to be exact) may it not be, and those few cells are rounded by ``round``.
    """
    values = np.asarray(matrix, dtype=float)
    scaled = values * 1e6
    out = np.rint(scaled) / 1e6
    doubtful = (np.abs(scaled - np.floor(scaled) - 0.5) < 1e-6) | (np.abs(scaled) >= 2.0 ** 50)
    if doubtful.any():
        out[doubtful] = [round(v, 6) for v in values[doubtful].tolist()]
    return (out + 0.0).tolist()


def _sheet_rows(header, labels, matrix):
    rows = [[None] + list(header)]
    for label, row in zip(labels, _rounded(matrix)):
        rows.append([label] + row)
    return rows


def _write_csv(path, rows):
    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerows([['' if cell is None else cell for cell in row] for row in rows])
    with open(path, 'w', newline='', encoding='utf-8') as handle:
        handle.write(text.getvalue())


def _write_xlsx(path, sheets, engine='rustpy_xlsxwriter'):
    """Write [(title, rows)] to ``path``; None cells stay empty, str and float cells typed."""
    if engine == 'openpyxl':
        from openpyxl import Workbook
        book = Workbook(write_only=True)
        for title, rows in sheets:
            sheet = book.create_sheet(title)
            for row in rows:
                sheet.append(row)
        book.save(path)
        return
    if engine == 'rustpy_xlsxwriter':
        _write_rust(path, sheets)
        return
    if engine != 'xlsxwriter':
        raise ValueError(f'unknown engine {engine!r}; expected one of {ENGINES}')
    import xlsxwriter
    book = xlsxwriter.Workbook(str(path), {'constant_memory': True, 'strings_to_formulas': False,
                                           'strings_to_urls': False})
    try:
        for title, rows in sheets:
            sheet = book.add_worksheet(title)
            for r, row in enumerate(rows):
                if row[0] is None:
                    sheet.write_row(r, 1, row[1:])
                else:
                    sheet.write_string(r, 0, row[0])
                    sheet.write_row(r, 1, row[1:])
    finally:
        book.close()


def _write_rust(path, sheets):
    """Write [(title, rows)] with rustpy-xlsxwriter: row 0 is the header (A1 empty)."""
    import rustpy_xlsxwriter
    entries = []
    for title, rows in sheets:
        keys = [''] + list(rows[0][1:])
        records = [dict(zip(keys, row)) for row in rows[1:]]
        entries.append((title, records))
    rustpy_xlsxwriter.write_worksheets(entries, str(path))


def _check_state(state):
    positions = np.asarray(state.positions, dtype=float)
    speeds = np.asarray(state.speeds, dtype=float)
    if positions.ndim != 3 or positions.shape[2] != 2 or speeds.shape != positions.shape[:2]:
        raise ValueError('state must have positions (H, T, 2) and speeds (H, T)')
    if not (np.all(np.isfinite(positions)) and np.all(np.isfinite(speeds))):
        raise ValueError('state holds non-finite values')
    return positions, speeds


def write_motion_tables(state, xlsx_path, csv_stem, engine='rustpy_xlsxwriter') -> None:
    """
    Write result1 / result4 style tables: sheets 位置 (2H rows) and 速度 (H rows) x T times.

    Columns '<t> s' from the integer times of ``state``; also writes
    '<csv_stem>_位置.csv' and '<csv_stem>_速度.csv'.  ``engine``: one of ``ENGINES``.
    """
    positions, speeds = _check_state(state)
    header = time_labels(state.times)
    if len(header) != positions.shape[1]:
        raise ValueError('state.times does not match the state arrays')
    n_handles = positions.shape[0]
    pos_matrix = positions.transpose(0, 2, 1).reshape(2 * n_handles, -1)
    pos_rows = _sheet_rows(header, position_labels(n_handles), pos_matrix)
    speed_rows = _sheet_rows(header, speed_labels(n_handles), speeds)
    _write_xlsx(xlsx_path, [(POSITION_SHEET, pos_rows), (SPEED_SHEET, speed_rows)], engine)
    stem = str(csv_stem)
    _write_csv(Path(f'{stem}_{POSITION_SHEET}.csv'), pos_rows)
    _write_csv(Path(f'{stem}_{SPEED_SHEET}.csv'), speed_rows)


def write_snapshot_table(state_one_time, xlsx_path, csv_path,
                         engine='rustpy_xlsxwriter') -> None:
    """
    Write a result2 style table: one row per handle, columns 横坐标x (m), 纵坐标y (m), 速度 (m/s).

    ``state_one_time`` must hold exactly one time (T = 1).
    """
    positions, speeds = _check_state(state_one_time)
    if positions.shape[1] != 1:
        raise ValueError(f'snapshot needs a state at one time, got T = {positions.shape[1]}')
    names = handle_names(positions.shape[0])
    matrix = np.column_stack((positions[:, 0, 0], positions[:, 0, 1], speeds[:, 0]))
    rows = _sheet_rows(SNAPSHOT_COLUMNS, names, matrix)
    _write_xlsx(xlsx_path, [('Sheet1', rows)], engine)
    _write_csv(Path(csv_path), rows)


__all__ = ['ENGINES', 'handle_names', 'position_labels', 'speed_labels', 'time_labels',
           'write_motion_tables', 'write_snapshot_table']
