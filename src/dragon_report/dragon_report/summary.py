"""
summary.md: each answer beside the source paper's printed value and why they differ.

``summary_text(answers, graph)`` returns the markdown; ``write_summary`` writes it.  The paper's
figures are read from ``paper_values`` (its claims); ``graph`` (a ``graph_record.GraphRecord``,
filled in by the main job's playback, ``dragon_bringup.job_playback``) adds the ROS graph's
service answers and the bag's message counts (``graph_record.graph_lines``).  Units: m, s, m/s.
"""

import datetime
import math
from pathlib import Path
from typing import Optional

import numpy as np

from . import paper_markdown
from .answers import SAMPLE_HANDLES
from .contest_tables import handle_names
from .graph_record import graph_lines, GraphRecord
from .markdown_table import f6, fmt, row
from .paper_values import claim


def _sample_table(state, times, title):
    lines = ['', '#### ' + title, '',
             row('handle', *('t = %g s' % t for t in times)),
             row(*(['---'] * (len(times) + 1)))]
    names = handle_names(state.positions.shape[0])
    index = [int(np.argmin(np.abs(state.times - t))) for t in times]
    for k in SAMPLE_HANDLES:
        if k >= len(names):
            continue
        for what in ('x (m)', 'y (m)', 'speed (m/s)'):
            vals = []
            for i in index:
                if what == 'x (m)':
                    v = state.positions[k, i, 0]
                elif what == 'y (m)':
                    v = state.positions[k, i, 1]
                else:
                    v = state.speeds[k, i]
                vals.append(f6(v))
            lines.append(row('%s %s' % (names[k], what), *vals))
    return lines


def summary_text(answers, graph: Optional[GraphRecord] = None, run_dir=None) -> str:
    """Return the whole summary.md as text (see module docstring)."""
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
    lines += _answer_rows(answers, contest)
    if contest:
        lines += ['', "## Why ours and the paper's numbers differ where they do", '']
        lines += _why(answers)
    if answers.paper is not None:
        lines += [''] + paper_markdown.section_lines(answers.paper, '##')
    lines += _detail_sections(answers)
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
    """
    g = dragon.geometry
    lines = ['Dragon: %d benches (head %g m, body and tail %g m, width %g m, handle holes %g m '
             'from the ends); coil-in pitch %g m from %g rad; head %g m/s; turnaround pitch %g m, '
             'circle r = %g m, R1 / R2 = %g; handle speed limit %g m/s.' % (
                 g.n_benches, g.head_length, g.body_length, g.width, g.hole_offset,
                 dragon.coil_in_pitch, dragon.start_angle, dragon.head_speed,
                 dragon.turnaround_pitch, dragon.turnaround_radius, dragon.radius_ratio,
                 dragon.speed_limit)]
    if dragon.is_contest():
        return lines + ["This is the contest's dragon (problem A of the 2024 CUMCM)."]
    return lines + ["**This is NOT the contest's dragon**: %s differ from the contest's; the "
                    "source paper's numbers are for the contest's dragon and are not compared "
                    'here.' % ', '.join('%s %g (contest %g)' % d for d in dragon.differences())]


def _answer_rows(answers, contest):
    """Return the table of answers; the paper column only for the contest's dragon."""
    config = answers.config
    head = [row('question', 'ours (pure cores)', 'paper', 'note') if contest else
            row('question', 'ours (pure cores)', '', ''), row('---', '---', '---', '---')]
    lines = []

    def answer(question, ours, paper, note):
        # For another dragon the paper's column and the notes about it hold nothing.
        return row(question, ours, paper, note) if contest else row(question, ours, '', '')
    c = answers.contact
    if c is not None:
        paper = claim('coil_in_end_s')
        lines.append(answer('coil-in limit time (pitch %.2f m)' % config.coil_in_pitch,
                            '%.6f s' % c.time, paper.quoted(),
                            paper.compare(c.time) + ' (its 1 s grid)'))
        lines.append(answer('first touching pair (bench, 0 = head)',
                            '%d and %d' % (c.bench_a, c.bench_b), 'not found', ''))
    p = answers.pitch
    if p is not None:
        best = p.best
        paper = claim('min_pitch_m')
        lines.append(answer('minimal pitch (%s, tol %g m)' % (best.method, config.pitch_tolerance),
                            '%.6f m' % best.answer, paper.quoted(), paper.compare(best.answer)))
        if p.end_only is not None:
            lines.append(answer('... if only the moment the head reaches the circle is checked',
                                '%.6f m' % p.end_only.answer, 'not found',
                                'end-only check: %+.4f m, too small' % (
                                    p.end_only.answer - best.answer)))
    ta = answers.turnaround
    if ta is not None:
        paper = claim('s_curve_total_m')
        lines.append(answer('S-curve length (pitch %.1f m, r = %.1f m)' % (ta.pitch, ta.radius),
                            '%.6f m' % ta.curve.total_length, paper.quoted(),
                            paper.compare(ta.curve.total_length)))
        radii = [claim(key).quoted() for key in ('arc1_radius_m', 'arc2_radius_m')]
        lines.append(answer('arc radii R1, R2 (R1 = %g R2)' % config.radius_ratio,
                            ', '.join('%.6f m' % arc.radius for arc in ta.curve.arcs),
                            ', '.join(radii), ''))
        spread = max(ta.lengths_by_ratio.values()) - min(ta.lengths_by_ratio.values())
        lines.append(answer('does changing the arc radii (R1 / R2) shorten it?',
                            'no: length spread %.2e m over ratios %s'
                            % (spread, ', '.join('%g' % r for r in ta.lengths_by_ratio)),
                            'not found', 'R phi is independent of R1 / R2'))
        if ta.ga:
            g = ta.ga
            shorter = g['collision_free'] and g['total_length'] < ta.curve.total_length - 1e-6
            lines.append(answer(
               'does moving the tangent points inward shorten it? (GA, population %d, %d '
               'generations, seed %d, %s)' % (
                   config.ga_population, config.ga_generations, config.ga_seed,
                   g.get('source', '')),
               '%s: %.6f m%s, collision free: %s' % (
                   'yes' if shorter else 'not found shorter', g['total_length'],
                   ' at entry radius %.4f m, R1 / R2 = %.4f' % (
                       g['entry_radius'], g['radius_ratio']) if 'entry_radius' in g else '',
                   g['collision_free']),
               'not found', 'contest curve %.6f m' % ta.curve.total_length))
    h = answers.max_head_speed
    if h is not None:
        lines.append(answer('maximum head speed (handles <= %g m/s)' % config.speed_limit,
                            '%.6f m/s' % h.head_speed, 'not found', ''))
        lines.append(answer('... reached by handle / at time',
                            'handle %d (ties: %s) at t = %.6f s'
                            % (h.handle_index, ', '.join(str(k) for k in h.tied_handles), h.time),
                            'not found', ''))
    return head + lines


def _why(answers):
    config = answers.config
    out = []
    if answers.contact is not None:
        out.append(
            '- Coil-in limit: we find the first sign change of the exact signed clearance of '
            'every non-adjacent pair (rate-bounded steps that cannot skip a contact, then '
            "brentq to 1e-9 s), here %.6f s. The paper's %s is the first whole second "
            'at which an overlap can be seen (below).' % (answers.contact.time,
                                                          claim('coil_in_end_s').quoted()))
    if answers.pitch is not None:
        best = answers.pitch.best
        paper = claim('min_pitch_m')
        out.append(
            '- Minimal pitch: feasibility here means no contact at ANY moment while the head '
            'coils in from theta = %g pi to the %.1f m circle (continuous check), and the '
            'search stops at a %g m bracket (ours %.6f m, the paper %s: %s). Where a '
            'method differs it is in the check, not the search: a check only at the moment the '
            'head reaches the circle (end-only) misses contacts on the way in, and a coarse '
            'time step misses short ones, so such a check calls a too-small pitch feasible%s.'
            % (config.dragon.start_angle / math.pi, config.turnaround_radius,
               config.pitch_tolerance, best.answer, paper.quoted(), paper.compare(best.answer),
               '' if answers.pitch.end_only is None else
               ' (end-only here: %.6f m)' % answers.pitch.end_only.answer))
    if answers.turnaround is not None:
        paper = claim('s_curve_total_m')
        below = answers.turnaround.curve.total_length - paper.value
        out.append(
            '- S-curve length: closed form (two tangent arcs, total R phi with R = R1 + R2 fixed '
            "by the entry point), so it depends only on the pitch and the circle; the paper's "
            'Table 3 total (%s) is %.4f m %s it (below). Changing R1 / R2 cannot '
            'shorten it: both arcs sweep the same angle phi and R1 + R2 is fixed.'
            % (paper.quoted(), abs(below), 'below' if below >= 0.0 else 'above'))
    if answers.max_head_speed is not None:
        out.append(
            '- Maximum head speed: handle speeds scale linearly with the head speed, so we '
            'compute the exact speed ratios from the rigid links (no finite differences) and '
            'solve v * max ratio = limit; a central-difference estimate over a 1 s step smooths '
            'the kinks where handles cross the arc joints and under-estimates the peak ratio.')
    return out


def _detail_sections(answers):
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
    if answers.coil_in_state is not None:
        lines += ['', '## Sample table values', '']
        lines += _sample_table(answers.coil_in_state, config.sample_times,
                               'Coil-in (result1.xlsx)')
    if answers.turnaround_state is not None:
        lines += _sample_table(answers.turnaround_state, config.turnaround_sample_times,
                               'Turnaround (result4.xlsx)')
    if answers.contact is not None:
        c = answers.contact
        lines += ['', '#### At the coil-in limit (result2.xlsx)', '',
                  row('handle', 'x (m)', 'y (m)', 'speed (m/s)'),
                  row('---', '---', '---', '---')]
        names = handle_names(c.positions.shape[0])
        for k in SAMPLE_HANDLES:
            if k < len(names):
                lines.append(row(names[k], f6(c.positions[k, 0]), f6(c.positions[k, 1]),
                                 f6(c.speeds[k])))
    return lines


def write_summary(run_dir, answers, graph=None):
    """Write ``run_dir/summary.md``; return its path."""
    path = Path(run_dir) / 'summary.md'
    path.write_text(summary_text(answers, graph, run_dir=Path(run_dir).name), encoding='utf-8')
    return path


__all__ = ['dragon_lines', 'summary_text', 'write_summary']
