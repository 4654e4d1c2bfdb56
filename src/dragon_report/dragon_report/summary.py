"""
summary.md: each answer beside the source paper's printed value and why they differ.

``summary_text(answers, graph)`` returns the markdown; ``write_summary`` writes it.  This
module puts the sections in order; each is written by the module of its idea: the dragon's
lines and the search and turnaround details here, the answers beside the paper's figures
(``answer_table``, which reads them from ``paper_values``), the comparison with the paper
(``paper_markdown``), the sample rows of the contest's tables (``sample_values``), and what the
ROS graph did (``graph_record``: ``graph``, a ``GraphRecord`` filled in by the main job's
playback, ``dragon_bringup.job_playback``, adds the graph's service answers and the bag's
message counts).  Units: m, s, m/s.
"""

import datetime
from pathlib import Path
from typing import Optional

from . import paper_markdown
from .answer_table import answer_rows, why_lines
from .dragon_text import differences_text, ratios_text
from .graph_record import graph_lines, GraphRecord
from .markdown_table import fmt, row
from .sample_values import sample_lines


def summary_text(answers, graph: Optional[GraphRecord] = None, run_dir=None) -> str:
    """
    Return the whole summary.md as text.

    Parameters
    ----------
    answers : answers.Answers
        What the report computed.
    graph : graph_record.GraphRecord, optional
        What the main job's ROS graph did (None: no graph section).
    run_dir : str, optional
        The run folder's name, said in the "Generated" line.

    Returns
    -------
    str
        The markdown, ending with a newline.

    """
    config = answers.config
    now = datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M:%S UTC')
    lines = ['# Bench Dragon: results', ''] + dragon_lines(config.dragon) + [
             '', 'Generated %s%s.' % (now, ' in `%s`' % run_dir if run_dir else '')]
    contest = config.dragon.is_contest()
    if contest:
        lines += ['', '## Answers beside the source paper', '',
                  'The paper column quotes the figures printed in the source paper (improved '
                  'golden-section search, SAT, genetic algorithm; its text is in '
                  '../shared/paper); "not found" means it prints none. Every printed number '
                  'beside ours, with the cause of each difference: "Against the source paper" '
                  'below.', '']
    else:
        lines += ['', '## Answers', '']
    lines += answer_rows(answers, contest)
    if contest:
        lines += ['', "## Why ours and the paper's numbers differ where they do", '']
        lines += why_lines(answers)
    if answers.paper is not None:
        lines += [''] + paper_markdown.section_lines(answers.paper, '##')
    lines += _detail_sections(answers) + sample_lines(answers)
    if graph is not None:
        lines += graph_lines(answers, graph)
    if answers.failures:
        lines += ['', '## Steps that did not produce an answer', '']
        lines += ['- `%s`: %s' % (k, v) for k, v in answers.failures.items()]
    lines += ['', '## Time per step (s)', '']
    lines += ['- %s: %.1f' % (k, v) for k, v in answers.seconds.items()]
    return '\n'.join(lines) + '\n'


def dragon_lines(dragon):
    """
    Return the summary's first lines: the dragon computed for, and whether it is the contest's.

    A dragon that differs from the contest's says so plainly and lists each key that differs:
    the source paper's numbers are for the contest's dragon, so they are not compared then.
    Its turnaround is named from its shape (``Dragon.shape()``), whatever its number of arcs.
    """
    g = dragon.geometry
    lines = ['Dragon: %d benches (head %g m, body and tail %g m, width %g m, handle holes %g m '
             'from the ends); coil-in pitch %g m from %g rad; head %g m/s; turnaround pitch %g m, '
             'circle r = %g m, %s; handle speed limit %g m/s.' % (
                 g.n_benches, g.head_length, g.body_length, g.width, g.hole_offset,
                 dragon.coil_in_pitch, dragon.start_angle, dragon.head_speed,
                 dragon.turnaround_pitch, dragon.turnaround_radius,
                 ratios_text(dragon.shape()), dragon.speed_limit)]
    if dragon.is_contest():
        return lines + ["This is the contest's dragon (problem A of the 2024 CUMCM)."]
    return lines + ["**This is NOT the contest's dragon**: %s differ from the contest's; the "
                    "source paper's numbers are for the contest's dragon and are not compared "
                    'here.' % differences_text(dragon)]


def _detail_sections(answers):
    """Return the minimal-pitch methods' table and the turnaround's lengths and GA plan."""
    config = answers.config
    lines = []
    if answers.pitch is not None:
        lines += ['', '## Minimal-pitch search: methods compared', '',
                  'One shared cache of real feasibility checks answers every method (monotone '
                  'inference: a pitch below a known-infeasible one is infeasible, above a '
                  'known-feasible one feasible), so all methods see the same predicate and '
                  'their final brackets overlap; %d real '
                  'coil-in checks were run in all.' % answers.pitch.real_evaluations, '',
                  row('method', 'pitch (m)', 'iterations', 'predicate calls',
                      'final bracket (m)'),
                  row('---', '---', '---', '---', '---')]
        for m, r in answers.pitch.results.items():
            lines.append(row(m, '%.6f' % r.answer, r.iterations, r.evaluations,
                             '[%.6f, %.6f]' % (r.lower, r.upper)))
    ta = answers.turnaround
    if ta is not None:
        lines += ['', '## Turnaround S-curve', '',
                  row('R1 / R2', 'total length (m)'), row('---', '---')]
        lines += [row('%g' % r, '%.9f' % v) for r, v in ta.lengths_by_ratio.items()]
        if ta.ga:
            lines += ['', 'GA plan (population %d, generations cap %d, seed %d): %s.'
                      % (config.ga_population, config.ga_generations, config.ga_seed,
                         ', '.join('%s = %s' % (k, fmt(v) if isinstance(v, float) else v)
                                   for k, v in ta.ga.items()
                                   if k not in ('best_history', 'mean_history')))]
    return lines


def write_summary(run_dir, answers, graph=None):
    """
    Write ``run_dir/summary.md`` (``summary_text``).

    Parameters
    ----------
    run_dir : str or Path
        The run folder (it must exist).
    answers : answers.Answers
        What the report computed.
    graph : graph_record.GraphRecord, optional
        What the main job's ROS graph did.

    Returns
    -------
    Path
        The file written.

    """
    path = Path(run_dir) / 'summary.md'
    path.write_text(summary_text(answers, graph, run_dir=Path(run_dir).name), encoding='utf-8')
    return path
