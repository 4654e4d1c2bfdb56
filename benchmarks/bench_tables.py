"""
Contest tables at disk speed: result1 / result4 (.xlsx + both CSVs) against openpyxl write-only.

Baseline: ``write_motion_tables(..., engine='openpyxl')``, the former writer (openpyxl in
write-only mode).  Ours: the default engine (rustpy-xlsxwriter, the Rust writer; CSVs formatted
in memory and written at once); XlsxWriter in constant-memory mode (the pure-Python fallback)
is timed too, for the record.  Both write the same files from the same state (224 x 301 coil-in,
224 x 201 turnaround), alternating, three times each; the medians are compared.
Target: >= 5x for each table.  Exit code 1 when a target is missed.  Run:
scripts/ros_env.sh python benchmarks/bench_tables.py
"""

from pathlib import Path
import statistics
import sys
import tempfile
import time

from dragon_kinematics.scenarios import coil_in, turnaround
from dragon_report.contest_tables import ENGINES, write_motion_tables
import numpy as np

TARGET = 5.0
ROUNDS = 3


def timed_write(state, folder, name, engine):
    start = time.perf_counter()
    write_motion_tables(state, folder / f'{name}.xlsx', folder / name, engine=engine)
    return time.perf_counter() - start


def main():
    tables = {'result1 (224 x 301)': coil_in().state(np.arange(0.0, 301.0)),
              'result4 (224 x 201)': turnaround().state(np.arange(-100.0, 101.0))}
    missed = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for engine in ENGINES:      # imports
            timed_write(tables['result4 (224 x 201)'], folder, 'warm', engine)
        for label, state in tables.items():
            runs = {engine: [] for engine in ENGINES}
            for _ in range(ROUNDS):
                for engine in runs:
                    runs[engine].append(timed_write(state, folder, 'table', engine))
            ours = statistics.median(runs['rustpy_xlsxwriter'])
            fallback = statistics.median(runs['xlsxwriter'])
            base = statistics.median(runs['openpyxl'])
            ratio = base / ours
            print(f'{label}: xlsx + 2 CSVs  rustpy-xlsxwriter {ours:.2f} s, XlsxWriter '
                  f'{fallback:.2f} s ({base / fallback:.1f}x), openpyxl write-only '
                  f'{base:.2f} s: {ratio:.1f}x (target >= {TARGET:g}x)')
            if ratio < TARGET:
                missed.append(label)
    if missed:
        print('MISSED: ' + ', '.join(missed))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
