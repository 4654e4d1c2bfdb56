"""
The comparison with the source paper as markdown: summary.md's section and the docs page.

``section_lines(comparison, level)`` returns the markdown lines (headings at ``level``);
``doc_text(comparison)`` the whole of docs/paper_comparison.md (no timestamp: the same
comparison gives the same page).  ``python -m dragon_report.paper_markdown PATH`` computes the
full comparison and writes the page.
"""

import math
import sys

from dragon_kinematics import contest
from dragon_kinematics.bench import BenchGeometry
import numpy as np

from . import paper_tables_check, paper_values
from .markdown_table import head as _head, row as _row

__all__ = ['doc_text', 'section_lines']

#: Handle spacings (m) of the contest's head bench and body benches.
LINKS_M = tuple(float(v) for v in BenchGeometry().link_lengths()[:2])


def _c(key):
    """Return the paper's figure ``key`` as printed, with its unit ('413 s')."""
    return paper_values.claim(key).quoted()


def _v(key):
    """Return the paper's figure ``key`` as a float."""
    return paper_values.claim(key).value


def _power(x):
    """Write a tolerance such as 1e-06 as the text does: '1e-6'."""
    mantissa, exponent = ('%.0e' % x).split('e')
    return '%se%d' % (mantissa, int(exponent))


def _ordinal(n):
    """Return '14th' for 14, '1st' for 1, '22nd' for 22, '13th' for 13."""
    last = {1: 'st', 2: 'nd', 3: 'rd'}.get(n % 10, 'th')
    return '%d%s' % (n, 'th' if n % 100 in (11, 12, 13) else last)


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
    window = contest.COIL_IN_WINDOW_S
    theta0 = contest.COIL_IN_THETA0_RAD
    least, pair = c.at_checked_moment
    cm = [_v('head_link_cm'), _v('body_link_cm')]
    on_arcs_s = c.curve.total_length / contest.HEAD_SPEED_M_S
    rows = [
        ('coil-in end, pitch %g m (§3, after Fig. 2)' % contest.COIL_IN_PITCH_M,
         _c('coil_in_end_s'), '%.6f s, benches %d and %d' % c.contact,
         '%+.6f s' % (c.contact[0] - _v('coil_in_end_s')), _grid_coil_in(c)),
        ('moment of Figs. 2 and 3 (§3)', _c('checked_moment_s'),
         '%s at %s; least clearance %.4f m (benches %d and %d)'
         % (('no contact' if least > 0.0 else 'contact', _c('checked_moment_s'), least) + pair),
         '-', 'an illustration, not a result'),
        ('minimal pitch (abstract, §3 after Fig. 5, §4 (1))', _c('min_pitch_m'),
         '%.6f m' % c.pitch, '%+.6f m' % (c.pitch - _v('min_pitch_m')),
         "the paper's value is larger than ours; no coarser check reproduces it (they all "
         'give smaller pitches, see "Minimal pitch" below)'),
        ('S-curve length, GA result (§4 (2))', _c('ga_total_m'),
         'contest curve %.6f m; shortest followable %s' % (
             c.curve.total_length,
             '%.6f m (entry r = %.6f m)' % (c.shortest[1], c.shortest[0])
             if c.shortest else 'not computed (quick run)'),
         "%+.4f m against the paper's own %s" % (_v('ga_total_m') - _v('s_curve_total_m'),
                                                 _c('s_curve_total_m')),
         "one digit away from the paper's own total (abstract, Table 3): a typo; no ratio "
         'with the tangent points on the %g m circle gives less than %.6f m, and a %s curve '
         'needs the entry point at r = %.6f m' % (
             contest.TURNAROUND_RADIUS_M, c.curve.total_length, _c('ga_total_m'),
             c.entry_for_ga_total)),
        ('speed deviation of the segments (§4 (3))', 'below ' + _c('speed_deviation_m_s'),
         'up to %.6f m/s below the head (handle %d, t = %g s); above %s from t = '
         '%.3f s; consecutive handles differ by at most %.6f m/s'
         % (sp['max_deficit'], sp['handle'], sp['time'], _c('speed_deviation_m_s'),
            sp['crossing'], sp['max_adjacent']),
         '%+.6f m/s' % (sp['max_deficit'] - sp['limit']),
         'read as each handle against the head (%g m/s) the claim fails over %g-%g s, also in '
         "the paper's own Table 2 (tail %.6f m/s below at %g s); it holds for consecutive "
         'handles' % (contest.HEAD_SPEED_M_S, window[0], window[1], sp['paper_table_deficit'],
                      window[1])),
        ('spiral factor b = p / (2 pi), eq. (2)', _c('spiral_b_m'), '%.6f m/rad' % ours_b,
         'x %.2f' % (_v('spiral_b_m') / ours_b),
         'a slip of the decimal point: %g / (2 pi) = %.6f; its Table 1 is computed with '
         'that (head at %g m at theta = %g pi)' % (contest.COIL_IN_PITCH_M, ours_b,
                                                   ours_b * theta0, theta0 / math.pi)),
        ('handle spacing, head and body benches (§3)',
         '%s, %s' % (_c('head_link_cm'), _c('body_link_cm')), '%g m, %g m' % LINKS_M,
         '%g' % max(abs(round(100.0 * ours) - paper) for ours, paper in zip(LINKS_M, cm)),
         'bench length minus twice the %g m hole offset' % contest.HANDLE_OFFSET_M),
        ('turn-around stage (§3, stage (2))', '%s to %s' % (_c('turn_start_s'),
                                                            _c('turn_end_s')),
         'the head is on the arcs from 0 to %.6f s' % on_arcs_s, '-',
         'whole seconds: the head enters the arcs at 0 s and leaves them during the %s '
         'second' % _ordinal(math.ceil(on_arcs_s))),
    ]
    return rows


def contest_b():
    """Return b = p / (2 pi) of the contest's coil-in pitch p: the spiral's factor (m/rad)."""
    return contest.COIL_IN_PITCH_M / (2.0 * np.pi)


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
    sweep = abs(a1.sweep_angle)
    r1, r2 = _v('arc1_radius_m'), _v('arc2_radius_m')
    lines += ['', 'Both arcs of an S-curve with R1 = %g R2 tangent at the %g m circle sweep the '
              "same angle (%.6f rad), so one of the paper's two sweep angles (%s and "
              '%s rad) is a typo: its own arc lengths divided by its radii give %.4f and '
              '%.4f rad, the second value. Its arc lengths are %.4f m and %.4f m shorter than '
              "its radii times the tangent arcs' sweep (%.4f and %.4f m), so its total is "
              '%.4f m below ours: its GA design is close to, not exactly, the tangent S-curve.'
              % ((contest.RADIUS_RATIO, contest.TURNAROUND_RADIUS_M, sweep,
                  paper_values.claim('arc1_sweep_rad').printed,
                  paper_values.claim('arc2_sweep_rad').printed) + tuple(_implied(t3)) + (
                  r1 * sweep - _v('arc1_length_m'), r2 * sweep - _v('arc2_length_m'),
                  r1 * sweep, r2 * sweep, c.curve.total_length - _v('s_curve_total_m')))]
    return lines


def _implied(t3):
    """Sweep angles (rad) the paper's own arc lengths and radii imply."""
    radii = [float(v) for v in t3.rows[1][1]]
    lengths = [float(v) for v in t3.rows[3][1]]
    return [length / radius for length, radius in zip(lengths, radii)]


def _pitch_lines(c):
    from .paper_comparison import PITCH_GRID_M, PITCH_TOLERANCE
    claimed = _v('min_pitch_m')
    lines = _head('check / search (our cores)', 'minimal pitch (m)',
                  'against ' + _c('min_pitch_m'))
    lines.append(_row('ours: every moment of the coil-in to r = %g m, certified, to %s m'
                      % (contest.TURNAROUND_RADIUS_M, _power(PITCH_TOLERANCE)),
                      '%.6f' % c.pitch, '%+.6f' % (c.pitch - claimed)))
    if c.pitch_grid:
        lines.append(_row('pitch grid of %s m, our check (refused, accepted)'
                          % _power(PITCH_GRID_M),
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
        lines.append(_row('improved golden section on our check, [%.2f, %.2f] m, stop at '
                          'h <= %g m' % (c.golden_bracket + (tol,)), '%.6f' % answer,
                          '%+.6f' % (answer - claimed)))
    if c.claimed_pitch_margin is not None:
        lines += ['', 'A sampled or end-only check can only miss contacts, so each gives a '
                  'pitch at or below ours; %s is %.2f mm above ours. What does give '
                  'it: a clearance margin, since pitch %s keeps %.2f mm between the '
                  'closest benches all the way to the circle; or a longer coil-in, since its '
                  'first contact comes when the head is at r = %.4f m; or a search stopped at '
                  'a width h >= %.2f mm (any answer within h / 2 of the threshold). The paper '
                  'prints none of these settings.'
                  % (_c('min_pitch_m'), 1e3 * (claimed - c.pitch), _c('min_pitch_m'),
                     1e3 * c.claimed_pitch_margin, c.claimed_pitch_contact_radius,
                     2e3 * (claimed - c.pitch))]
    return lines


def _table1_lines(c):
    t = c.table1
    names = paper_tables_check.our_rows()
    cells = t.paper.size
    columns = t.paper.shape[1]
    lines = ["Read as labelled, the paper's rows explain %d of its %d cells (magnitudes within "
             '%g m). The assignment of its %d rows to our %d rows that explains the most '
             'cells explains %d: every label holds the row above it (head x missing, the '
             'body-51 rows and tail y left out).' % (t.literal_explained, cells,
                                                     paper_tables_check.MATCH_TOL_M,
                                                     len(t.labels), len(names), t.explained),
             '']
    lines += _head('printed label', 'holds our', 'cells explained', 'same sign as ours')
    for i, label in enumerate(t.labels):
        lines.append(_row(label, names[t.mapping[i]],
                          '%d / %d' % (t.counts[i, t.mapping[i]], columns),
                          '%d / %d' % (t.same_sign[i].sum(), columns)))
    lines += ['', 'Under that mapping %d of %d cells equal ours to the printed 6 decimals; '
              '%d cells have the opposite sign to ours (no reflection of the plane explains '
              "them: it would flip whole rows). The radii |(x, y)| of the paper's points, "
              'free of the signs, show its chain is short: its head lies on our spiral (radius '
              'within %.1e m of ours, %.1e m along it), and each handle behind it lies nearer '
              'the head than ours, by %.4f m (body 101) to %.4f m (body 201) along the spiral at '
              '0 s, about %.1e m per bench: its links are that much shorter than the rigid '
              'spacing (head link from its 0 s cells: %.6f m for %g m).'
              % (int(t.exact.sum()), cells, int((~t.same_sign).sum()),
                 float(np.abs(t.radius_offset['head']).max()),
                 float(np.abs(t.arc_offset['head']).max()),
                 float(-t.arc_offset['body 101'][0]), float(-t.arc_offset['body 201'][0]),
                 float(-t.arc_offset['body 201'][0] / 201.0), t.head_link, LINKS_M[0]),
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
             'did not compute; ours are %.4f-%g m/s there) and its head row is the given '
             '%g m/s. %d of its %d cells equal our exact speeds at the printed decimals. Its '
             'body-1 row is within %.1e m/s of a difference over one second of our exact '
             'positions (central, dt = 0.5 s), while its formula (11) on the 1 s grid '
             '(dt = 1 s) gives up to %.1e m/s less than the exact speed; the rows further '
             'back scatter by up to %.1e m/s around that, with the chain error of Table 1.'
             % (t.exact[:, 0].min(), t.exact[:, 0].max(), contest.HEAD_SPEED_M_S,
                int(t.agree.sum()), t.paper.size,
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
    lines += ['', sub + ' Minimal pitch: what gives ' + _c('min_pitch_m'), '']
    lines += _pitch_lines(c)
    lines += ['', sub + ' Table 3 (S-curve arcs, pitch %g m, R1 = %g R2), cell by cell'
              % (contest.TURNAROUND_PITCH_M, contest.RADIUS_RATIO), '']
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
    'of the coil-in from theta = %g pi until the head reaches the %g m circle, decided by the '
    'same certified search; the improved golden section, plain golden section and bisection '
    'reach the same bracket (`figures/pitch_search.png`).' % (
        contest.COIL_IN_THETA0_RAD / math.pi, contest.TURNAROUND_RADIUS_M),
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
