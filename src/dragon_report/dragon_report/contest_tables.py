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
CSV is formatted in memory and written at once, its numbers laid out by numpy (``_number_bytes``:
the bytes ``csv.writer`` writes, 10x faster), while the workbook is written in a second thread
(the Rust writer compresses without the GIL).  The libraries are imported only when a table is
written; rustpy-xlsxwriter's extension without its package (``_import_rust``).
"""

import csv
import functools
import importlib.machinery
import importlib.util
import io
import os
from pathlib import Path
import sys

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


def _rounded_array(matrix):
    """
    Float array rounded to 6 decimals (correctly rounded, as ``round``), no -0.0.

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
    return out + 0.0


def _sheet_rows(header, labels, values):
    """Rows of the sheet: [None, *header], then [label, *floats] (values already rounded)."""
    rows = [[None] + list(header)]
    for label, row in zip(labels, values.tolist()):
        rows.append([label] + row)
    return rows


def _csv_text(cells):
    """Cells (list of str) as one CSV line, as ``csv.writer`` writes it (quoting, CRLF)."""
    text = io.StringIO()
    csv.writer(text).writerow(cells)
    return text.getvalue()


def _number_bytes(values):
    """
    Return the cells' numbers as ``csv.writer`` writes them (``repr``), row by row: [bytes].

    Each row's numbers are joined by ',' and end with CRLF.  Laid out here: values that are
    6-decimal roundings (``_rounded_array``) within 1e-4 <= |v| < 1e9, or 0; a row holding
    another value (repr writes 5e-05 in exponent form) is None in the list.  Such a v is the
    double nearest q 1e-6 (q = rint(v 1e6)), and its shortest round-trip decimal,
    ``repr``, is q 1e-6 itself without trailing zeros: any other decimal as short is another
    multiple of 1e-6, at least 1e-6 away, while doubles below 1e9 are 1.2e-7 apart at most.
    The digits are laid out in a byte matrix by numpy and the unused places masked out.
    """
    q = np.rint(values * 1e6)
    size = np.abs(values)
    with np.errstate(invalid='ignore'):
        laid = (q / 1e6 == values) & ((size == 0.0) | ((size >= 1e-4) & (size < 1e9)))
    q = np.where(laid, q, 0.0)
    micro = np.abs(q).ravel()
    micro = micro.astype(np.int32 if micro.max() < 2.0 ** 31 else np.int64)
    whole, frac = np.divmod(micro, micro.dtype.type(10 ** 6))
    places = len(str(int(whole.max())))        # digits of the largest integral part
    rows, cols = values.shape
    # Per cell (one row of the transposed layout each): sign, integral digits, '.', 6 fraction
    # digits, ',' (or CRLF ending a row).
    chars = np.empty((places + 10, rows * cols), dtype=np.uint8)
    keep = np.ones(chars.shape, dtype=bool)
    chars[0], keep[0] = ord('-'), q.ravel() < 0
    ten = micro.dtype.type(10)
    for j in range(places, 0, -1):
        whole, digit = np.divmod(whole, ten)
        chars[j] = digit + ord('0')
        keep[j] = (whole > 0) | (digit > 0) | (j == places)
    chars[places + 1] = ord('.')
    shown = np.full(frac.shape, 6, dtype=np.int8)     # fraction digits written: 1..6
    for k in range(6):
        frac, digit = np.divmod(frac, ten)
        chars[places + 7 - k] = digit + ord('0')
        if k < 5:
            shown -= (shown == 6 - k) & (digit == 0)
    keep[places + 2:places + 8] = np.arange(6)[:, None] < shown
    chars[places + 8], keep[places + 9] = ord(','), False
    last = np.arange(cols - 1, rows * cols, cols)
    chars[places + 8, last], chars[places + 9, last] = ord('\r'), ord('\n')
    keep[places + 9, last] = True
    flat = chars.T[keep.T]
    ends = np.cumsum(keep.sum(axis=0).reshape(rows, cols).sum(axis=1))
    whole_rows = laid.all(axis=1).tolist()
    return [flat[a:b].tobytes() if ok else None
            for a, b, ok in zip(np.concatenate(([0], ends[:-1])), ends, whole_rows)]


def _write_csv(path, header, labels, values):
    """
    Write the sheet (header row, then label and numbers per row) as UTF-8 CSV in one write.

    The bytes are those of ``csv.writer`` over ``_sheet_rows`` (floats by ``repr``, CRLF);
    the numbers are formatted by ``_number_bytes`` (0.15 s of ``csv.writer`` for result1),
    a row it does not lay out by ``csv.writer``.
    """
    numbers = _number_bytes(values) if values.size else [None] * len(values)
    lines = [_csv_text([''] + list(header)).encode('utf-8')]
    for label, row, text in zip(labels, values, numbers):
        if text is None:
            lines.append(_csv_text([label] + row.tolist()).encode('utf-8'))
        else:
            lines.append(_csv_text([label, '']).encode('utf-8')[:-2] + text)
    data = b''.join(lines)
    with open(path, 'wb') as handle:
        handle.write(data)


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


@functools.lru_cache(maxsize=1)
def _import_rust():
    """
    Return rustpy-xlsxwriter's compiled module, whose ``write_worksheets`` is the package's.

    The package's ``__init__`` re-exports the extension's functions unchanged and reads its
    own distribution metadata when imported (importlib.metadata: 40 ms, a tenth of a
    ``dragon_answer q1``), so the extension is loaded on its own, under its own name in
    ``sys.modules`` (a later import of the package then finds it there; a PyO3 module cannot
    be initialised twice).  Anything unexpected: the package is imported as usual.
    """
    name = 'rustpy_xlsxwriter.rustpy_xlsxwriter'
    if name not in sys.modules:
        try:
            spec = importlib.util.find_spec('rustpy_xlsxwriter')
            paths = [os.path.join(folder, 'rustpy_xlsxwriter' + suffix)
                     for folder in spec.submodule_search_locations
                     for suffix in importlib.machinery.EXTENSION_SUFFIXES]
            found = importlib.util.spec_from_file_location(
                name, next(p for p in paths if os.path.exists(p)))
            module = importlib.util.module_from_spec(found)
            found.loader.exec_module(module)
            module.write_worksheets
            sys.modules[name] = module
        except (AttributeError, ImportError, OSError, StopIteration, TypeError):
            import rustpy_xlsxwriter
            return rustpy_xlsxwriter
    return sys.modules[name]


def _write_rust(path, sheets):
    """Write [(title, rows)] with rustpy-xlsxwriter: row 0 is the header (A1 empty)."""
    entries = []
    for title, rows in sheets:
        keys = [''] + list(rows[0][1:])
        records = [dict(zip(keys, row)) for row in rows[1:]]
        entries.append((title, records))
    _import_rust().write_worksheets(entries, str(path))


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
    pos_values = _rounded_array(positions.transpose(0, 2, 1).reshape(2 * n_handles, -1))
    speed_values = _rounded_array(speeds)
    sheets = [(POSITION_SHEET, position_labels(n_handles), pos_values),
              (SPEED_SHEET, speed_labels(n_handles), speed_values)]
    _write_files(xlsx_path, [(title, _sheet_rows(header, labels, values))
                             for title, labels, values in sheets], engine,
                 [(Path(f'{csv_stem}_{title}.csv'), header, labels, values)
                  for title, labels, values in sheets])


def _write_files(xlsx_path, sheets, engine, csvs):
    """
    Write the workbook and the CSVs [(path, header, labels, values)].

    rustpy-xlsxwriter compresses without the GIL, so its workbook is written in a second
    thread while this one formats and writes the CSVs (the two took 0.15 s each for result1).
    """
    if engine != 'rustpy_xlsxwriter':
        _write_xlsx(xlsx_path, sheets, engine)
        for args in csvs:
            _write_csv(*args)
        return
    import threading
    _import_rust()    # the import holds the GIL: before the thread
    failure = []

    def write():
        try:
            _write_xlsx(xlsx_path, sheets, engine)
        except BaseException as error:  # noqa: B902 - raised again in the calling thread
            failure.append(error)
    worker = threading.Thread(target=write, name='xlsx')
    worker.start()
    try:
        for args in csvs:
            _write_csv(*args)
    finally:
        worker.join()
    if failure:
        raise failure[0]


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
    values = _rounded_array(np.column_stack((positions[:, 0, 0], positions[:, 0, 1],
                                             speeds[:, 0])))
    _write_files(xlsx_path, [('Sheet1', _sheet_rows(SNAPSHOT_COLUMNS, names, values))], engine,
                 [(Path(csv_path), SNAPSHOT_COLUMNS, names, values)])


__all__ = ['ENGINES', 'handle_names', 'position_labels', 'speed_labels', 'time_labels',
           'write_motion_tables', 'write_snapshot_table']
