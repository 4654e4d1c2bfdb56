"""
summary.md's table of answers, beside the source paper's printed figures, and why they differ.

``answer_rows(answers, contest)`` is the table: one row per answer, with the paper's figure
(``paper_values``' claims) and a note when ``contest`` (the contest's dragon: the paper's
figures are for it), empty cells otherwise.  ``why_lines(answers)`` explains each difference
(the contest's dragon only).  The turnaround's arcs are named from its shape (``dragon_text``),
so no row counts them.  Units: m, s, m/s.
"""

import math

from .dragon_text import radius_names, relation_text
from .markdown_table import row
from .paper_values import claim

__all__ = ['answer_rows', 'why_lines']


def answer_rows(answers, contest):
    """
    Return the table of answers as markdown lines (header first).

    Parameters
    ----------
    answers : answers.Answers
        What the report computed; a step that is None adds no row.
    contest : bool
        Whether the dragon is the contest's: then the paper column and the notes are filled.

    Returns
    -------
    list of str
        The header, its rule, then one row per answer.

    """
    head = [row('question', 'ours (pure cores)', 'paper', 'note') if contest else
            row('question', 'ours (pure cores)', '', ''), row('---', '---', '---', '---')]
    lines = []
    for rows in (_contact_rows, _pitch_rows, _turnaround_rows, _head_speed_rows):
        for question, ours, paper, note in rows(answers):
            # For another dragon the paper's column and the notes about it hold nothing.
            lines.append(row(question, ours, paper, note) if contest
                         else row(question, ours, '', ''))
    return head + lines


def _contact_rows(answers):
    c = answers.contact
    if c is None:
        return []
    paper = claim('coil_in_end_s')
    return [('coil-in limit time (pitch %.2f m)' % answers.config.coil_in_pitch,
             '%.6f s' % c.time, paper.quoted(), paper.compare(c.time) + ' (its 1 s grid)'),
            ('first touching pair (bench, 0 = head)', '%d and %d' % (c.bench_a, c.bench_b),
             'not found', '')]


def _pitch_rows(answers):
    p = answers.pitch
    if p is None:
        return []
    best, paper = p.best, claim('min_pitch_m')
    rows = [('minimal pitch (%s, tol %g m)' % (best.method, answers.config.pitch_tolerance),
             '%.6f m' % best.answer, paper.quoted(), paper.compare(best.answer))]
    if p.end_only is not None:
        rows.append(('... if only the moment the head reaches the circle is checked',
                     '%.6f m' % p.end_only.answer, 'not found',
                     'end-only check: %+.4f m, too small' % (p.end_only.answer - best.answer)))
    return rows


def _turnaround_rows(answers):
    ta = answers.turnaround
    if ta is None:
        return []
    paper, shape = claim('s_curve_total_m'), ta.curve.shape
    radii = [claim(key).quoted() for key in ('arc1_radius_m', 'arc2_radius_m')]
    spread = max(ta.lengths_by_ratio.values()) - min(ta.lengths_by_ratio.values())
    rows = [('S-curve length (pitch %.1f m, r = %.1f m)' % (ta.pitch, ta.radius),
             '%.6f m' % ta.curve.total_length, paper.quoted(),
             paper.compare(ta.curve.total_length)),
            ('arc radii %s (%s)' % (', '.join(radius_names(shape)), relation_text(shape)),
             ', '.join('%.6f m' % arc.radius for arc in ta.curve.arcs), ', '.join(radii), ''),
            ('does changing the arc radii (R1 / R2) shorten it?',
             'no: length spread %.2e m over ratios %s'
             % (spread, ', '.join('%g' % r for r in ta.lengths_by_ratio)),
             'not found', 'R phi is independent of R1 / R2')]
    if ta.ga:
        rows.append(_ga_row(answers.config, ta))
    return rows


def _ga_row(config, ta):
    g = ta.ga
    shorter = g['collision_free'] and g['total_length'] < ta.curve.total_length - 1e-6
    where = (' at entry radius %.4f m, R1 / R2 = %.4f' % (g['entry_radius'], g['radius_ratio'])
             if 'entry_radius' in g else '')
    return ('does moving the tangent points inward shorten it? (GA, population %d, %d '
            'generations, seed %d, %s)' % (config.ga_population, config.ga_generations,
                                           config.ga_seed, g.get('source', '')),
            '%s: %.6f m%s, collision free: %s' % ('yes' if shorter else 'not found shorter',
                                                  g['total_length'], where, g['collision_free']),
            'not found', 'contest curve %.6f m' % ta.curve.total_length)


def _head_speed_rows(answers):
    h = answers.max_head_speed
    if h is None:
        return []
    return [('maximum head speed (handles <= %g m/s)' % answers.config.speed_limit,
             '%.6f m/s' % h.head_speed, 'not found', ''),
            ('... reached by handle / at time', 'handle %d (ties: %s) at t = %.6f s'
             % (h.handle_index, ', '.join(str(k) for k in h.tied_handles), h.time),
             'not found', '')]


def why_lines(answers):
    """
    Return the bullets that explain where ours and the paper's figures differ, and why.

    Parameters
    ----------
    answers : answers.Answers
        What the report computed for the contest's dragon; a step that is None adds none.

    Returns
    -------
    list of str
        Markdown bullets, one per answer.

    """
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
