"""
Start-up: each ``dragon_answer qN`` as the README runs it, against a bare ``import numpy``.

Yardsticks, timed in the same run, interleaved with the questions:
* ``.venv/bin/python -c "import numpy"`` in the environment the answers get (scripts/ros_env.sh:
  the venv, the overlay, the cached environment): the interpreter's own start and numpy's, which
  every question pays;
* the xlsx writer's own cost on the same workbook: rustpy-xlsxwriter's ``write_worksheets`` on
  the cells the question itself wrote (read back from its CSVs), in this process.  The writer
  compresses at zlib's default level and offers no setting, so its deflate is a fixed cost of
  q1 / q2 / q4 that no code of ours can shorten, and one that scales with the machine unlike an
  import (docs/performance.md, start-up round 3).
Ours: ``scripts/ros2_run dragon_report dragon_answer qN --out TMP --overwrite`` (the README's
command; contest files into a temporary folder), start to exit, the whole command: bash,
environment, imports, the answer, its contest files.  ``ROUNDS`` interleaved rounds, each
command once per round (order rotated), best of the rounds: the machine is shared, the least
disturbed run is the one that measures the code.

Judged in CPU time (the process and its children, user and system, ``os.wait4``; the writer's
in this process likewise), the wall time printed beside it, every process on the CPU that was
idlest at the start (``yardsticks.idle_cpus``).  In wall time, under other sessions' load 10,
q2 came out 2.99 in one run and 2.1 in others (time slices of other processes lengthen a
0.5 s question more than a 0.18 s import); in CPU time with two CPUs, numpy's BLAS threads
spun on the second one when it was idle and the import's CPU time moved from 0.16 s to
0.27 s with the load.  On one CPU numpy starts no BLAS threads: the import costs 0.09-0.11 s
and every question as much less, so the ratios are higher than the wall ratios of two CPUs
(q2 2.1 before).  A question that waits instead of working would show in the wall ratio
only.
Target: (question - its writer) / numpy import <= ``TARGET`` (3.0) for each.  Measured so:
q1 2.2-2.3, q2 2.5-2.6, q4 2.2-2.3, q5 2.2-2.5 here at load 2.5-3.4 (docs/performance.md);
before, in wall time with two CPUs, 1.6-2.65 here idle and with one core loaded, 1.8-2.1 on
the issue's faster machine, q5 2.53 on a 2x slower one.  3.0 catches our part of a question
(imports, the answer, the CSVs: 1.2-1.6 numpy imports) 25-65 % slower (q2 the tightest),
and a heavy library imported at start again (scipy: +2 numpy imports) anywhere.

Each answer printed must be the one the tests hold to independent values (tests/
test_dragon_answer.py: mpmath head position, mpmath coil-in limit, closed-form S-curve length,
mpmath head speed) to the printed digits, and the same lines as ``python -m
dragon_bringup.processes`` (the Python resolution) prints. Exit code 1 when a target or an answer
is missed. Run: make bench (tests/ on PYTHONPATH), or
PYTHONPATH=tests scripts/ros_env.sh python benchmarks/bench_startup.py
"""

import csv
import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import time

from test_dragon_answer import (  # the tests' references, one source (tests/ on PYTHONPATH)
    COIL_IN_LIMIT_S, head_at, MAX_HEAD_SPEED_M_S, s_curve_length)
from yardsticks import idle_cpus

ROOT = Path(__file__).resolve().parents[1]
TARGET = 3.0
ROUNDS = 11
QUESTIONS = ('q1', 'q2', 'q4', 'q5')
# The workbook each question writes: (CSV it also writes, sheet), one per sheet.
WORKBOOKS = {'q1': (('result1_位置.csv', '位置'), ('result1_速度.csv', '速度')),
             'q2': (('result2.csv', 'Sheet1'),),
             'q4': (('result4_位置.csv', '位置'), ('result4_速度.csv', '速度'))}
VENV_PYTHON = str(ROOT / '.venv' / 'bin' / 'python')
ROS2_RUN = str(ROOT / 'scripts' / 'ros2_run')


def expected_lines():
    """Return {question: regex of its answer line} from the independent references."""
    x, y = head_at(300)
    return {
        'q1': r'q1: coil-in table 224 handles x 301 times; head at t = 300 s: \(%.6f, %.6f\) m'
              % (x, y),
        'q2': r'q2: coil-in limit %.6f s: benches 0 and 8 touch' % COIL_IN_LIMIT_S,
        'q4': r'q4: S-curve length %.6f m ' % s_curve_length(),
        'q5': r'q5: maximum head speed %.6f m/s ' % MAX_HEAD_SPEED_M_S,
    }


def answer_lines(text):
    """Return the printed answer lines without the timing line ('    0.27 s; wrote ...')."""
    return [line for line in text.splitlines() if not line.startswith('    ')]


def run(argv):
    """
    Run ``argv`` to its exit; return (wall s, CPU s, stdout); a failure raises.

    The CPU time is the process's and its children's, user and system (``os.wait4``): the time
    slices other processes take of a shared core count in the wall time only.
    """
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        text, errors = out.read().decode(), err.read().decode(errors='replace')
    if proc.returncode != 0:
        raise RuntimeError('%s exited with %d: %s' % (' '.join(argv), proc.returncode,
                                                      errors.strip()))
    return wall, usage.ru_utime + usage.ru_stime, text


def check_answers(out):
    """Return the questions whose answer differs from the reference or from the Python path."""
    wrong = []
    for q, pattern in expected_lines().items():
        text = run([ROS2_RUN, 'dragon_report', 'dragon_answer', q, '--out', out,
                    '--overwrite'])[2]
        old = run([VENV_PYTHON, '-m', 'dragon_bringup.processes', 'dragon_report',
                   'dragon_answer', q, '--out', out, '--overwrite'])[2]
        if not re.match(pattern, text) or answer_lines(text) != answer_lines(old):
            print('%s: printed %r, expected /%s/ and %r' % (q, text, pattern, old))
            wrong.append(q)
    return wrong


def workbook_entries(out, question):
    """Return rustpy-xlsxwriter's sheets of the question's workbook, from the CSVs it wrote."""
    entries = []
    for name, sheet in WORKBOOKS.get(question, ()):
        with open(os.path.join(out, name), newline='', encoding='utf-8') as f:
            header, *rows = list(csv.reader(f))
        keys = [''] + header[1:]
        entries.append((sheet, [dict(zip(keys, [row[0]] + [float(v) for v in row[1:]]))
                                for row in rows]))
    return entries


def writer_s(entries, folder):
    """Return the writer's own CPU time (s) on ``entries`` (0 for a question without one)."""
    if not entries:
        return 0.0
    import rustpy_xlsxwriter
    start = time.process_time()
    rustpy_xlsxwriter.write_worksheets(entries, os.path.join(folder, 'yardstick.xlsx'))
    return time.process_time() - start


def main():
    idle = idle_cpus()
    cpu = next(iter(idle))
    os.sched_setaffinity(0, {cpu})     # this process, the writer's yardstick and every command
    print('every timed process on CPU %d, the idlest of the last second (idle: %s)'
          % (cpu, ', '.join('CPU %d %.0f %%' % (c, 100 * v) for c, v in idle.items())))
    with tempfile.TemporaryDirectory() as out:
        commands = {'numpy': [VENV_PYTHON, '-c', 'import numpy']}
        commands.update({q: [ROS2_RUN, 'dragon_report', 'dragon_answer', q, '--out', out,
                             '--overwrite'] for q in QUESTIONS})
        wrong = check_answers(out)       # also the warm-up: files cached, folder written
        books = {q: workbook_entries(out, q) for q in QUESTIONS}
        best = {name: float('inf') for name in commands}      # CPU s
        wall = dict(best)
        writer = {q: float('inf') for q in QUESTIONS}
        names = list(commands)
        for r in range(ROUNDS):
            for name in names[r % len(names):] + names[:r % len(names)]:
                elapsed, cpu, _ = run(commands[name])
                best[name], wall[name] = min(best[name], cpu), min(wall[name], elapsed)
                if name in writer:
                    writer[name] = min(writer[name], writer_s(books[name], out))
    base = best['numpy']
    print('yardstick python -c "import numpy": %.0f ms CPU, %.0f ms wall (best of %d, %d cores, '
          'load %.1f)' % (base * 1e3, wall['numpy'] * 1e3, ROUNDS, os.cpu_count(),
                          os.getloadavg()[0]))
    missed = []
    for q in QUESTIONS:
        ratio = (best[q] - writer[q]) / base
        print("dragon_answer %s: %.0f ms CPU = %.2fx numpy (wall %.2fx); its workbook's writer "
              'alone %.0f ms; without it %.2fx (target <= %gx)'
              % (q, best[q] * 1e3, best[q] / base, wall[q] / wall['numpy'], writer[q] * 1e3,
                 ratio, TARGET))
        if ratio > TARGET:
            missed.append(q)
    if wrong:
        print('WRONG ANSWERS: ' + ', '.join(wrong))
    if missed:
        print('MISSED: ' + ', '.join(missed))
    return 1 if missed or wrong else 0


if __name__ == '__main__':
    sys.exit(main())
