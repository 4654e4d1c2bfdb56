"""
Each ``dragon_answer qN`` imports only what its question needs (docs/performance.md, start-up).

The installed script runs in a child Python that prints ``sys.modules`` at exit; a module a
question does not need (rclpy, scipy: 0.3 s; numpy.ma: 25 ms; PyYAML without --params / -p;
importlib.metadata, which setuptools' entry-point wrapper and rustpy-xlsxwriter's package load;
the other table writers; another question's core) fails here, so an import added at the top of
a module on the question's path is caught.
"""

import json
import subprocess
import sys

from graph_helpers import executable
import pytest

# numpy.ma: numpy's median and quantile import it (25 ms).
NEVER = ('rclpy', 'dragon_msgs', 'yaml', 'matplotlib', 'openpyxl', 'xlsxwriter', 'shapely',
         'numpy.ma')
# Beyond NEVER, per question (q2's broad phase is numpy's: scipy only for the frame check).
# importlib.metadata: rustpy-xlsxwriter's package reads its metadata (contest_tables loads its
# extension alone).
NOT_NEEDED = {'q1': ('scipy', 'dragon_collision', 'dragon_planner', 'importlib.metadata'),
              'q2': ('scipy', 'dragon_planner', 'importlib.metadata'),
              'q4': ('scipy', 'importlib.metadata'),
              'q5': ('scipy', 'importlib.metadata', 'rustpy_xlsxwriter')}
PROBE = ('import atexit, json, runpy, sys\n'
         'atexit.register(lambda: print("MODULES " + json.dumps(sorted(sys.modules))))\n'
         'sys.argv = sys.argv[1:]\n'
         'runpy.run_path(sys.argv[0], run_name="__main__")\n')


def modules_of(question, out):
    script = executable('dragon_report', 'dragon_answer')
    done = subprocess.run([sys.executable, '-c', PROBE, script, question, '--out', str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    line = [x for x in done.stdout.splitlines() if x.startswith('MODULES ')][-1]
    assert line and question + ':' in done.stdout
    return set(json.loads(line[len('MODULES '):]))


@pytest.mark.parametrize('question', sorted(NOT_NEEDED))
def test_question_imports_only_what_it_needs(question, tmp_path):
    modules = modules_of(question, tmp_path)
    assert 'numpy' in modules and 'dragon_kinematics' in modules   # the probe sees imports
    loaded = sorted(m for m in modules for top in NEVER + NOT_NEEDED[question]
                    if m == top or m.startswith(top + '.'))
    assert not loaded, '%s imported %s' % (question, ', '.join(loaded))
