"""
Start-up: each ``dragon_answer qN`` as the README runs it, against a bare ``import numpy``.

Baseline: ``.venv/bin/python -c "import numpy"`` in the environment the answers get
(scripts/ros_env.sh: the venv, the overlay, the cached environment), so both pay one interpreter
start. Ours: ``scripts/ros2_run dragon_report dragon_answer qN --out TMP --overwrite`` (the
README's command; contest files into a temporary folder), wall time to exit, the whole command:
bash, environment, imports, the answer, its contest files. ``ROUNDS`` interleaved rounds, each
command once per round (order rotated), best of the rounds: the machine is shared, the least
disturbed run is the one that measures the code. Target: every ratio <= 2.5.

Each answer printed must be the one the tests hold to independent values (tests/
test_dragon_answer.py: mpmath head position, mpmath coil-in limit, closed-form S-curve length,
mpmath head speed) to the printed digits, and the same lines as ``python -m
dragon_bringup.processes`` (the Python resolution) prints. Exit code 1 when a target or an answer
is missed. Run: scripts/ros_env.sh python benchmarks/bench_startup.py
"""

import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tests'))

from test_dragon_answer import (  # noqa: E402 - the tests' references, one source
    COIL_IN_LIMIT_S, head_at, MAX_HEAD_SPEED_M_S, s_curve_length)

TARGET = 2.5
ROUNDS = 7
QUESTIONS = ('q1', 'q2', 'q4', 'q5')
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
    """Run ``argv`` to its exit; return (wall s, stdout); a failure raises."""
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError('%s exited with %d: %s' % (' '.join(argv), done.returncode,
                                                      done.stderr.strip()))
    return wall, done.stdout


def check_answers(out):
    """Return the questions whose answer differs from the reference or from the Python path."""
    wrong = []
    for q, pattern in expected_lines().items():
        _, text = run([ROS2_RUN, 'dragon_report', 'dragon_answer', q, '--out', out,
                       '--overwrite'])
        _, old = run([VENV_PYTHON, '-m', 'dragon_bringup.processes', 'dragon_report',
                      'dragon_answer', q, '--out', out, '--overwrite'])
        if not re.match(pattern, text) or answer_lines(text) != answer_lines(old):
            print('%s: printed %r, expected /%s/ and %r' % (q, text, pattern, old))
            wrong.append(q)
    return wrong


def main():
    with tempfile.TemporaryDirectory() as out:
        commands = {'numpy': [VENV_PYTHON, '-c', 'import numpy']}
        commands.update({q: [ROS2_RUN, 'dragon_report', 'dragon_answer', q, '--out', out,
                             '--overwrite'] for q in QUESTIONS})
        wrong = check_answers(out)       # also the warm-up: files cached, folder written
        best = {name: float('inf') for name in commands}
        names = list(commands)
        for r in range(ROUNDS):
            for name in names[r % len(names):] + names[:r % len(names)]:
                best[name] = min(best[name], run(commands[name])[0])
    base = best['numpy']
    print('baseline python -c "import numpy": %.0f ms (best of %d, %d cores, load %.1f)'
          % (base * 1e3, ROUNDS, os.cpu_count(), os.getloadavg()[0]))
    missed = []
    for q in QUESTIONS:
        ratio = best[q] / base
        print('dragon_answer %s: %.0f ms = %.2fx (target <= %gx)'
              % (q, best[q] * 1e3, ratio, TARGET))
        if ratio > TARGET:
            missed.append(q)
    if wrong:
        print('WRONG ANSWERS: ' + ', '.join(wrong))
    if missed:
        print('MISSED: ' + ', '.join(missed))
    return 1 if missed or wrong else 0


if __name__ == '__main__':
    sys.exit(main())
