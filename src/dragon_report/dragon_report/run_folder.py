"""
A run folder and the whole report written into it: result tables, figures and summary.md.

Pure: no rclpy.  ``new_run_dir`` makes a fresh timestamped folder; ``build_report(run_dir,
config)`` computes the answers (``answers``) unless given, and writes the contest files
(``contest_files``), the figures (``figure_files``) and summary.md (``summary``) into it.
"""

import datetime
from pathlib import Path

from .answers import compute_answers
from .contest_files import write_tables
from .summary import write_summary

__all__ = ['build_report', 'new_run_dir']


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
    from .figure_files import write_figures   # matplotlib only when figures are drawn
    write_tables(run_dir, answers)
    write_figures(run_dir, answers, progress)
    write_summary(run_dir, answers, graph)
    return answers
