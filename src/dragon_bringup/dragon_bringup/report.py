"""
The contest report from the pure cores: answers, result tables, figures and summary.md.

Pure: no rclpy.  ``build_report(run_dir, config)`` computes the answers (``answers``), writes
the contest files (``contest_files``), the figures (``report_figures``) and summary.md
(``summary``) into ``run_dir``; ``new_run_dir`` makes a fresh timestamped folder.  The names
of those modules that the main job uses are re-exported here.
"""

import datetime
from pathlib import Path

from .answers import (Answers, coil_in_limit_answer, compute_answers, ReportConfig,
                      with_ga)
from .contest_files import write_tables
from .summary import GraphRecord, PAPER, summary_text, write_summary


def new_run_dir(out='runs', now=None):
    """Create and return ``out/<UTC timestamp>`` (suffix _2, _3 ... if it exists)."""
    now = now or datetime.datetime.now(datetime.timezone.utc)
    base = Path(out) / now.strftime('%Y%m%dT%H%M%SZ')
    candidate, n = base, 1
    while True:
        try:
            candidate.mkdir(parents=True, exist_ok=False)
            return candidate
        except FileExistsError:
            n += 1
            candidate = base.with_name('%s_%d' % (base.name, n))


def build_report(run_dir, config=None, progress=print, graph=None, answers=None,
                 pitch_predicate=None, skip=()):
    """
    Compute (unless ``answers`` is given) and write everything into ``run_dir``.

    Returns the ``Answers``. Tables and figures first, summary.md last.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    if answers is None:
        answers = compute_answers(config, progress, pitch_predicate=pitch_predicate, skip=skip)
    from .report_figures import write_figures   # matplotlib only when figures are drawn
    write_tables(run_dir, answers)
    write_figures(run_dir, answers, progress)
    write_summary(run_dir, answers, graph)
    return answers


__all__ = ['Answers', 'GraphRecord', 'PAPER', 'ReportConfig', 'build_report',
           'coil_in_limit_answer', 'compute_answers', 'new_run_dir', 'summary_text',
           'with_ga', 'write_summary', 'write_tables']
