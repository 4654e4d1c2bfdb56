"""
The comparison with the source paper as markdown: summary.md's section and the docs page.

``section_lines(comparison, level)`` returns the markdown lines (headings at ``level``);
``doc_text(comparison)`` the whole of docs/paper_comparison.md (no timestamp: the same
comparison gives the same page).  ``python -m dragon_report.paper_markdown PATH`` computes the
full comparison and writes the page.
"""

import sys

import numpy as np

from . import paper_tables_check, paper_values

__all__ = ['doc_text', 'section_lines']


def _row(*cells):
    return '| ' + ' | '.join(str(c).replace('|', '/') for c in cells) + ' |'


def _head(*cells):
    return [_row(*cells), _row(*(['---'] * len(cells)))]


def _c(key):
    item = paper_values.claim(key)
    return '%s %s' % (item.printed, item.unit)


def _grid_coil_in(c):
    g, n = c.grid_all, c.grid_nearest
    near = ('first overlap at t = %g s' % n.time if n.time is not None else
            'no overlap at any whole second up to %g s (the head reaches the spiral centre at '
            '%.2f s)' % (n.last_time, n.t_end))
    return ('our exact search: first contact at %.6f s; the paper tests whole seconds, and our '
            'check of every non-adjacent pair on t = 0, 1, 2, ... s first sees an overlap at '
            "%g s (benches %s), the paper's number; testing each bench only against the bench "
            "whose centre is nearest gives %s, because the head's nearest bench is not the one "
            'it hits (bench %d)' % (c.contact[0], g.time, ' and '.join(map(str, g.pairs[0])),
                                    near, c.contact[2]))


def _scalar_rows(c):
    sp = c.speed
    ours_b = contest_b()
    rows = [
        ('coil-in end, pitch 0.55 m (§3, after Fig. 2)', _c('coil_in_end_s'),
         '%.6f s, benches %d and %d' % c.contact,
         '%+.6f s' % (c.contact[0] - paper_values.claim('coil_in_end_s').value),
         _grid_coil_in(c)),
        ('moment of Figs. 2 and 3 (§3)', _c('checked_moment_s'),
         'no contact at 376 s; least clearance %.4f m (benches %d and %d)'
         % ((c.at_376[0],) + c.at_376[1]), '-', 'an illustration, not a result'),
        ('minimal pitch (abstract, §3 after Fig. 5, §4 (1))', _c('min_pitch_m'),
         '%.6f m' % c.pitch,
         '%+.6f m' % (c.pitch - paper_values.claim('min_pitch_m').value),
         "the paper's value is larger than ours; no coarser check reproduces it (they all "
         'give smaller pitches, see "Minimal pitch" below)'),
        ('S-curve length, GA result (§4 (2))', _c('ga_total_m'),
         'contest curve %.6f m; shortest followable %s' % (
             c.curve.total_length,
             '%.6f m (entry r = %.6f m)' % (c.shortest[1], c.shortest[0])
             if c.shortest else 'not computed (quick run)'),
         "%+.4f m against the paper's own 13.6206 m" % (
             paper_values.claim('ga_total_m').value
             - paper_values.claim('s_curve_total_m').value),
         "one digit away from the paper's own total (abstract, Table 3): a typo; no ratio "
         'with the tangent points on the 4.5 m circle gives less than %.6f m, and a %s curve '
         'needs the entry point at r = %.6f m' % (
             c.curve.total_length, _c('ga_total_m'), c.entry_for_ga_total)),
        ('speed deviation of the segments (§4 (3))', 'below ' + _c('speed_deviation_m_s'),
         'up to %.6f m/s below the head (handle %d, t = %g s); above 0.003 m/s from t = '
         '%.3f s; consecutive handles differ by at most %.6f m/s'
         % (sp['max_deficit'], sp['handle'], sp['time'], sp['crossing'], sp['max_adjacent']),
         '%+.6f m/s' % (sp['max_deficit'] - sp['limit']),
         'read as each handle against the head (1 m/s) the claim fails over 0-300 s, also in '
         "the paper's own Table 2 (tail %.6f m/s below at 300 s); it holds for consecutive "
         'handles' % sp['paper_table_deficit']),
        ('spiral factor b = p / (2 pi), eq. (2)', _c('spiral_b_m'), '%.6f m/rad' % ours_b,
         'x %.2f' % (paper_values.claim('spiral_b_m').value / ours_b),
         'a slip of the decimal point: 0.55 / (2 pi) = %.6f; its Table 1 is computed with '
         'that (head at 8.8 m at theta = 32 pi)' % ours_b),
        ('handle spacing, head and body benches (§3)',
         '%s, %s' % (_c('head_link_cm'), _c('body_link_cm')), '2.86 m, 1.65 m', '0',
         'bench length minus twice the 0.275 m hole offset'),
        ('turn-around stage (§3, stage (2))', '%s to %s' % (_c('turn_start_s'),
                                                            _c('turn_end_s')),
         'the head is on the arcs from 0 to %.6f s' % c.curve.total_length, '-',
         'whole seconds: the head enters the arcs at 0 s and leaves them during the 14th '
         'second'),
    ]
    return rows


def contest_b():
    """Return b = 0.55 m / (2 pi), the coil-in spiral's factor (m/rad)."""
    return 0.55 / (2.0 * np.pi)


def _table3_lines(c):
    a1, a2 = c.curve.arcs
    t3 = paper_values.tables()[3]
    ours = {
        t3.rows[0][0]: ['(%.6f, %.6f)' % tuple(a.center) for a in (a1, a2)],
        t3.rows[1][0]: ['%.6f' % a.radius for a in (a1, a2)],
        t3.rows[2][0]: ['%.6f' % abs(a.sweep_angle) for a in (a1, a2)],
        t3.rows[3][0]: ['%.6f' % a.length for a in (a1, a2)],
        t3.rows[4][0]: ['%.6f' % c.curve.total_length],
    }
    lines = _head('Table 3 row', 'arc', 'paper', 'ours', 'at the printed decimals')
    for label, cells in t3.rows:
        for k, printed in enumerate(cells):
            mine = ours[label][k]
            got = [float(v) for v in paper_values._numbers(printed)]
            want = [float(v) for v in paper_values._numbers(mine)]
            verdict = []
            for p, o, text in zip(got, want, paper_values._numbers(printed)):
                d = paper_values.decimals(text)
                verdict.append('agrees' if round(o, d) == p else '%+.*f' % (d + 1, o - p))
            lines.append(_row(label, k + 1 if len(cells) > 1 else 'both', printed, mine,
                              ', '.join(verdict)))
    lines += ['', 'Both arcs of an S-curve with R1 = 2 R2 tangent at the 4.5 m circle sweep the '
              "same angle (%.6f rad), so one of the paper's two sweep angles (3.071 and "
              '3.021 rad) is a typo: its own arc lengths divided by its radii give %.4f and '
              '%.4f rad, the second value. Its arc lengths are %.4f m and %.4f m shorter than '
              "its radii times the tangent arcs' sweep (%.4f and %.4f m), so its total is "
              '%.4f m below ours: its GA design is close to, not exactly, the tangent S-curve.'
              % ((abs(a1.sweep_angle),) + tuple(_implied(t3)) + (
                  3.0054 * abs(a1.sweep_angle) - 9.0803, 1.5027 * abs(a1.sweep_angle) - 4.5403,
                  3.0054 * abs(a1.sweep_angle), 1.5027 * abs(a1.sweep_angle),
                  c.curve.total_length - 13.6206))]
    return lines


def _implied(t3):
    """Sweep angles (rad) the paper's own arc lengths and radii imply."""
    radii = [float(v) for v in t3.rows[1][1]]
    lengths = [float(v) for v in t3.rows[3][1]]
    return [length / radius for length, radius in zip(lengths, radii)]


def _pitch_lines(c):
    claimed = paper_values.claim('min_pitch_m').value
    lines = _head('check / search (our cores)', 'minimal pitch (m)', 'against 0.4529 m')
    lines.append(_row('ours: every moment of the coil-in to r = 4.5 m, certified, to 1e-6 m',
                      '%.6f' % c.pitch, '%+.6f' % (c.pitch - claimed)))
    if c.pitch_grid:
        lines.append(_row('pitch grid of 1e-4 m, our check (refused, accepted)',
                          ' / '.join('%.4f' % p for p in c.pitch_grid),
                          '%+.4f' % (c.pitch_grid[-1] - claimed)))
    if c.end_only is not None:
        lines.append(_row('only the moment the head reaches the circle (end-only)',
                          '%.6f' % c.end_only, '%+.6f' % (c.end_only - claimed)))
    names = {'all_pairs': 'every pair on t = 0, 1, 2, ... s (and at the circle)',
             'nearest_centre': 'each bench against its nearest bench (centres) on the 1 s grid'}
    for check, (lower, upper, refused) in (c.grid_pitch or {}).items():
        note = '' if not refused else ' (not monotone: %s m refused above it)' % ', '.join(
            '%.6f' % p for p in refused)
        lines.append(_row(names[check], '%.6f' % (0.5 * (lower + upper)) + note,
                          '%+.6f' % (0.5 * (lower + upper) - claimed)))
    for tol, answer in (c.golden or {}).items():
        lines.append(_row('improved golden section on our check, [0.30, 0.55] m, stop at '
                          'h <= %g m' % tol, '%.6f' % answer, '%+.6f' % (answer - claimed)))
    if c.margin_4529 is not None:
        lines += ['', 'A sampled or end-only check can only miss contacts, so each gives a '
                  'pitch at or below ours; 0.4529 m is %.2f mm above ours. What does give '
                  'it: a clearance margin, since pitch 0.4529 m keeps %.2f mm between the '
                  'closest benches all the way to the circle; or a longer coil-in, since its '
                  'first contact comes when the head is at r = %.4f m; or a search stopped at '
                  'a width h >= %.2f mm (any answer within h / 2 of the threshold). The paper '
                  'prints none of these settings.'
                  % (1e3 * (claimed - c.pitch), 1e3 * c.margin_4529, c.radius_4529,
                     2e3 * (claimed - c.pitch))]
    return lines


def _table1_lines(c):
    t = c.table1
    names = paper_tables_check.our_rows()
    cells = t.paper.size
    lines = ["Read as labelled, the paper's rows explain %d of its %d cells (magnitudes within "
             '%g m). The assignment of its 11 rows to our 14 rows that explains the most '
             'cells explains %d: every label holds the row above it (head x missing, the '
             'body-51 rows and tail y left out).' % (t.literal_explained, cells,
                                                     paper_tables_check.MATCH_TOL_M,
                                                     t.explained), '']
    lines += _head('printed label', 'holds our', 'cells explained', 'same sign as ours')
    for i, label in enumerate(t.labels):
        lines.append(_row(label, names[t.mapping[i]], '%d / 6' % t.counts[i, t.mapping[i]],
                          '%d / 6' % t.same_sign[i].sum()))
    lines += ['', 'Under that mapping %d of %d cells equal ours to the printed 6 decimals; '
              '%d cells have the opposite sign to ours (no reflection of the plane explains '
              "them: it would flip whole rows). The radii |(x, y)| of the paper's points, "
              'free of the signs, show its chain is short: its head lies on our spiral (radius '
              'within %.1e m of ours, %.1e m along it), and each handle behind it lies nearer '
              'the head than ours, by %.4f m (body 101) to %.4f m (body 201) along the spiral at '
              '0 s, about %.1e m per bench: its links are that much shorter than the rigid '
              'spacing (head link from its 0 s cells: %.6f m for 2.86 m).'
              % (int(t.exact.sum()), cells, int((~t.same_sign).sum()),
                 float(np.abs(t.radius_offset['head']).max()),
                 float(np.abs(t.arc_offset['head']).max()),
                 float(-t.arc_offset['body 101'][0]), float(-t.arc_offset['body 201'][0]),
                 float(-t.arc_offset['body 201'][0] / 201.0), t.head_link),
              '', 'The cells that do not agree to 6 decimals (paper / ours under the mapping):',
              '']
    lines += _head('printed label (holds)', *('%g s' % s for s in
                                              paper_tables_check.TABLE_TIMES_S))
    mapped = t.mapped
    for i, label in enumerate(t.labels):
        row = []
        for j, printed in enumerate(t.printed[i]):
            row.append('=' if t.exact[i, j] else '%s / %.6f' % (printed, mapped[i, j]))
        lines.append(_row('%s (%s)' % (label, names[t.mapping[i]]), *row))
    return lines


def _table2_lines(c):
    t = c.table2
    steps = sorted(t.central, reverse=True)
    lines = ["The paper's speeds are 0 at 0 s (a central difference needs t = -1 s, which it "
             'did not compute; ours are 0.9993-1 m/s there) and its head row is the given '
             '1 m/s. %d of its 42 cells equal our exact speeds at the printed decimals. Its '
             'body-1 row is within %.1e m/s of a difference over one second of our exact '
             'positions (central, dt = 0.5 s), while its formula (11) on the 1 s grid '
             '(dt = 1 s) gives up to %.1e m/s less than the exact speed; the rows further '
             'back scatter by up to %.1e m/s around that, with the chain error of Table 1.'
             % (int(t.agree.sum()),
                float(np.abs(t.paper - t.central[0.5])[1, 1:].max()),
                float((t.exact - t.central[1.0]).max()),
                float(np.abs(t.paper - t.central[0.5])[2:, 1:].max())), '']
    lines += _head('handle', 'source', *('%g s' % s for s in paper_tables_check.TABLE_TIMES_S))
    for i, label in enumerate(t.labels):
        lines.append(_row(label, 'paper', *t.printed[i]))
        lines.append(_row('', 'ours exact', *('%.6f' % v for v in t.exact[i])))
        for dt in steps:
            lines.append(_row('', 'central difference, dt = %g s' % dt,
                              *('%.6f' % v for v in t.central[dt][i])))
    return lines


def section_lines(c, level='##'):
    """Return the comparison as markdown lines, headings at ``level`` ('##', '###')."""
    sub = level + '#'
    lines = [level + ' Against the source paper, number by number', '',
             "The paper column quotes the source paper's printed figures (its text: "
             "../shared/paper; place given as section); ours are this build's exact answers. "
             'Where a method of the paper can be rebuilt on our cores, the cause column says '
             'what it gives.', '']
    lines += _head('figure (where)', 'paper', 'ours', 'difference', 'cause')
    lines += [_row(*r) for r in _scalar_rows(c)]
    lines += ['', sub + ' Minimal pitch: what gives 0.4529 m', '']
    lines += _pitch_lines(c)
    lines += ['', sub + ' Table 3 (S-curve arcs, pitch 1.7 m, R1 = 2 R2), cell by cell', '']
    lines += _table3_lines(c)
    lines += ['', sub + ' Table 1 (positions), cell by cell', '']
    lines += _table1_lines(c)
    lines += ['', sub + ' Table 2 (speeds), cell by cell', '']
    lines += _table2_lines(c)
    return lines


def doc_text(c):
    """Return docs/paper_comparison.md for comparison ``c`` (from ``compute(full=True)``)."""
    return '\n'.join(
        ['# Our answers beside the source paper', '',
         'Generated by `python -m dragon_report.paper_markdown docs/paper_comparison.md` '
         '(tests/test_paper_comparison.py checks it is current); every `make run` writes the '
         'same section into `runs/<UTC timestamp>/summary.md` and the figure '
         "`figures/paper_table1.png`. The paper's tables are parsed from its text into "
         '`tests/data/paper_tables.json`.', '']
        + section_lines(c, '##') + ['', '## How our side is computed', ''] + _HOW) + '\n'


_HOW = [
    '- Coil-in limit: the first sign change of the exact signed clearance of every '
    'non-adjacent bench pair, stepped with rate bounds that cannot pass over a contact and '
    'refined by brentq to 1e-9 s (`dragon_collision.contact_search`).',
    '- Minimal pitch: a pitch is feasible when no two non-adjacent benches touch at any moment '
    'of the coil-in from theta = 32 pi until the head reaches the 4.5 m circle, decided by the '
    'same certified search; the improved golden section, plain golden section and bisection '
    'reach the same bracket (`figures/pitch_search.png`).',
    '- S-curve: closed form. R1 + R2 is fixed by the entry point and both arcs sweep the same '
    'angle, so the length does not depend on R1 / R2; only an entry point inside the circle is '
    'shorter, down to the radius where the chain can no longer follow the arcs continuously '
    '(`dragon_planner.turnaround_bound.smallest_entry_radius`).',
    '- Speeds: exact rigid-link ratios from handle to handle (no finite differences).',
]


def main(argv=None):
    """Compute the full comparison and write the docs page to ``argv[0]``."""
    from .paper_comparison import compute
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print('usage: python -m dragon_report.paper_markdown docs/paper_comparison.md',
              file=sys.stderr)
        return 2
    with open(argv[0], 'w', encoding='utf-8') as handle:
        handle.write(doc_text(compute(full=True)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
