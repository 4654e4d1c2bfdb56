"""
summary.md: each answer beside the source paper's printed value and why they differ.

``summary_text(answers, graph)`` returns the markdown; ``write_summary`` writes it.  ``graph``
(a ``GraphRecord``, filled in by ``main_job``) adds the ROS graph's service answers and the bag's
message counts.  Units: m, s, m/s.
"""

from dataclasses import dataclass, field
import datetime
from pathlib import Path
import time
from typing import Optional

import numpy as np

from . import paper_markdown
from .answers import SAMPLE_HANDLES
from .contest_tables import handle_names
from .paper_values import claim

#: The source paper's printed values (``paper_values``; None = the paper prints none).
PAPER = {
    'coil_in_limit_time_s': claim('coil_in_end_s').value,
    'coil_in_limit_pair': None,
    'min_pitch_m': claim('min_pitch_m').value,
    's_curve_length_m': claim('s_curve_total_m').value,
    's_curve_radii_m': '3.0054 m, 1.5027 m',
    'shorter_by_adjusting': None,
    'max_head_speed_mps': None,
    'max_head_speed_handle': None,
    'max_head_speed_time_s': None,
}


@dataclass(frozen=True)
class GraphRecord:
    """
    What the ROS graph did (plain data, filled in by main_job).

    services: name -> dict of answer fields (or {'error': reason}); playback: dict (time scale,
    window, wall seconds); bag_path: str; bag_counts: topic -> (message type, count[, lost]),
    lost: messages the recorder reports it never received (None: the bag has no report);
    bag_errors: deserialisation problems found reading the bag back; animations: file name under
    figures/ -> what was written (frames, size, encoding time) or why not.
    service_calls: the calls the graph answered, read from the bag's service events (dicts:
    service, request_ns, duration_s, success, message). route: what the path of the job's own
    (the parade loop) did: its description, length, playback and frames recorded.
    """

    services: dict
    playback: dict
    bag_path: str
    bag_counts: dict
    bag_errors: tuple = ()
    animations: dict = field(default_factory=dict)
    service_calls: tuple = ()
    route: dict = field(default_factory=dict)


def _fmt(value, digits=6, unit=''):
    if value is None:
        return 'not found'
    if isinstance(value, float):
        return ('%.*f' % (digits, value)) + (' ' + unit if unit else '')
    return str(value) + (' ' + unit if unit else '')


def _f6(value):
    """Format to 6 decimals without a '-0.000000'."""
    text = '%.6f' % value
    return '0.000000' if text == '-0.000000' else text


def compare(ours, paper, decimals, unit):
    """Say whether ``ours`` rounds to the paper's printed value (``decimals`` places)."""
    if paper is None:
        return ''
    if round(ours, decimals) == round(paper, decimals):
        return "agree to the paper's %d decimals" % decimals
    return 'differ by %+.*f %s' % (decimals + 2, ours - paper, unit)


def _row(*cells):
    # A '|' inside a cell (an error message...) would split the markdown table.
    return '| ' + ' | '.join(str(c).replace('|', '/') for c in cells) + ' |'


def _sample_table(state, times, title):
    lines = ['', '#### ' + title, '',
             _row('handle', *('t = %g s' % t for t in times)),
             _row(*(['---'] * (len(times) + 1)))]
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
                vals.append(_f6(v))
            lines.append(_row('%s %s' % (names[k], what), *vals))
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
        lines += _graph_section(answers, graph)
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
    head = [_row('question', 'ours (pure cores)', 'paper', 'note') if contest else
            _row('question', 'ours (pure cores)', '', ''), _row('---', '---', '---', '---')]
    lines = []

    def row(question, ours, paper, note):
        # For another dragon the paper's column and the notes about it hold nothing.
        return _row(question, ours, paper, note) if contest else _row(question, ours, '', '')
    c = answers.contact
    if c is not None:
        lines.append(row('coil-in limit time (pitch %.2f m)' % config.coil_in_pitch,
                         '%.6f s' % c.time, _fmt(PAPER['coil_in_limit_time_s'], 0, 's'),
                         compare(c.time, PAPER['coil_in_limit_time_s'], 0, 's')
                         + ' (its 1 s grid)'))
        lines.append(row('first touching pair (bench, 0 = head)',
                         '%d and %d' % (c.bench_a, c.bench_b), 'not found', ''))
    p = answers.pitch
    if p is not None:
        best = p.best
        lines.append(row('minimal pitch (%s, tol %g m)' % (best.method, config.pitch_tolerance),
                         '%.6f m' % best.answer, _fmt(PAPER['min_pitch_m'], 4, 'm'),
                         compare(best.answer, PAPER['min_pitch_m'], 4, 'm')))
        if p.end_only is not None:
            lines.append(row('... if only the moment the head reaches the circle is checked',
                             '%.6f m' % p.end_only.answer, 'not found',
                             'end-only check: %+.4f m, too small' % (
                                 p.end_only.answer - best.answer)))
    ta = answers.turnaround
    if ta is not None:
        lines.append(row('S-curve length (pitch %.1f m, r = %.1f m)' % (ta.pitch, ta.radius),
                         '%.6f m' % ta.curve.total_length,
                         _fmt(PAPER['s_curve_length_m'], 4, 'm'),
                         compare(ta.curve.total_length, PAPER['s_curve_length_m'], 4, 'm')))
        lines.append(row('arc radii R1, R2 (R1 = %g R2)' % config.radius_ratio,
                         ', '.join('%.6f m' % arc.radius for arc in ta.curve.arcs),
                         PAPER['s_curve_radii_m'], ''))
        spread = max(ta.lengths_by_ratio.values()) - min(ta.lengths_by_ratio.values())
        lines.append(row('does changing the arc radii (R1 / R2) shorten it?',
                         'no: length spread %.2e m over ratios %s'
                         % (spread, ', '.join('%g' % r for r in ta.lengths_by_ratio)),
                         'not found', 'R phi is independent of R1 / R2'))
        if ta.ga:
            g = ta.ga
            shorter = g['collision_free'] and g['total_length'] < ta.curve.total_length - 1e-6
            lines.append(row(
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
        lines.append(row('maximum head speed (handles <= %g m/s)' % config.speed_limit,
                         '%.6f m/s' % h.head_speed, 'not found', ''))
        lines.append(row('... reached by handle / at time',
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
            "brentq to 1e-9 s), here %.6f s. The paper's 413 s is the first whole second "
            'at which an overlap can be seen (below).' % answers.contact.time)
    if answers.pitch is not None:
        best = answers.pitch.best
        out.append(
            '- Minimal pitch: feasibility here means no contact at ANY moment while the head '
            'coils in from theta = 32 pi to the %.1f m circle (continuous check), and the '
            'search stops at a %g m bracket (ours %.6f m, the paper %.4f m: %s). Where a '
            'method differs it is in the check, not the search: a check only at the moment the '
            'head reaches the circle (end-only) misses contacts on the way in, and a coarse '
            'time step misses short ones, so such a check calls a too-small pitch feasible%s.'
            % (config.turnaround_radius, config.pitch_tolerance, best.answer,
               PAPER['min_pitch_m'], compare(best.answer, PAPER['min_pitch_m'], 4, 'm'),
               '' if answers.pitch.end_only is None else
               ' (end-only here: %.6f m)' % answers.pitch.end_only.answer))
    if answers.turnaround is not None:
        out.append(
            '- S-curve length: closed form (two tangent arcs, total R phi with R = R1 + R2 fixed '
            "by the entry point), so it depends only on the pitch and the circle; the paper's "
            'Table 3 total (13.6206 m) is 0.0006 m below it (below). Changing R1 / R2 cannot '
            'shorten it: both arcs sweep the same angle phi and R1 + R2 is fixed.')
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
                  _row('method', 'pitch (m)', 'iterations', 'predicate calls',
                       'final bracket (m)'),
                  _row('---', '---', '---', '---', '---')]
        for m, r in answers.pitch.results.items():
            lines.append(_row(m, '%.6f' % r.answer, r.iterations, r.evaluations,
                              '[%.6f, %.6f]' % (r.lower, r.upper)))
    ta = answers.turnaround
    if ta is not None:
        lines += ['', '## Turnaround S-curve', '',
                  _row('R1 / R2', 'total length (m)'), _row('---', '---')]
        lines += [_row('%g' % r, '%.9f' % v) for r, v in ta.lengths_by_ratio.items()]
        if ta.ga:
            lines += ['', 'GA plan (population %d, generations cap %d, seed %d): %s.'
                      % (config.ga_population, config.ga_generations, config.ga_seed,
                         ', '.join('%s = %s' % (k, _fmt(v) if isinstance(v, float) else v)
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
                  _row('handle', 'x (m)', 'y (m)', 'speed (m/s)'),
                  _row('---', '---', '---', '---')]
        names = handle_names(c.positions.shape[0])
        for k in SAMPLE_HANDLES:
            if k < len(names):
                lines.append(_row(names[k], _f6(c.positions[k, 0]), _f6(c.positions[k, 1]),
                                  _f6(c.speeds[k])))
    return lines


def _graph_section(answers, graph):
    lines = ['', '## The ROS graph', '',
             'Playback: %s.' % ', '.join('%s = %s' % kv for kv in graph.playback.items()), '',
             '### Planner services beside the pure cores', '',
             _row('service', 'answer from the graph', 'pure core in this process'),
             _row('---', '---', '---')]
    core = _core_for_services(answers)
    for name, fields in graph.services.items():
        shown = ', '.join('%s = %s' % (k, _fmt(v) if isinstance(v, float) else v)
                          for k, v in fields.items())
        lines.append(_row(name, shown or '(empty)', core.get(name, '')))
    lines += _route_section(graph)
    lines += ['', '### Bag `%s`' % graph.bag_path, '',
              _row('topic', 'type', 'messages'), _row('---', '---', '---')]
    for topic, (msgtype, count, *_) in sorted(graph.bag_counts.items()):
        lines.append(_row(topic, msgtype, count))
    reports = {t: c[2] for t, c in graph.bag_counts.items() if len(c) > 2 and c[2] is not None}
    if reports:
        lost = ', '.join('%s %d' % kv for kv in sorted(reports.items()) if kv[1])
        lines += ['', "Messages the recorder never received (its gap report, from the publishers' "
                  'sequence numbers): %s.' % (lost or 'none')]
    if graph.bag_errors:
        lines += ['', 'Problems reading the bag back:', '']
        lines += ['- ' + e for e in graph.bag_errors]
    else:
        lines += ['', 'Every message of the bag deserialized.']
    lines += _calls_section(graph.service_calls)
    if graph.animations:
        lines += ['', '### Animations', '']
        lines += ['- [figures/%s](figures/%s): %s' % (name, name, text)
                  for name, text in graph.animations.items()]
    return lines


def _route_section(graph):
    """Describe the path of the job's own: what was played, what the planner judged of it."""
    if not graph.route:
        return []
    lines = ['', '### Your path: %s' % graph.route.get('path', ''), '',
             'Published on `path` as a `nav_msgs/Path` and played by kinematics: %s.' % ', '.join(
                 '%s = %s' % kv for kv in graph.route.items() if kv[0] != 'path')]
    contact = graph.services.get('first_contact', {})
    if contact.get('success') and contact.get('contact'):
        lines += ['', '**First contact on this path: t = %.6f s, benches %d and %d** (planner '
                  '`first_contact`; the animation `figures/your_path.gif`).'
                  % (contact['time'], contact['bench_a'], contact['bench_b'])]
    elif contact:
        lines += ['', 'First contact on this path: %s.' % (contact.get('message')
                                                           or contact.get('error'))]
    speed = graph.services.get('path_head_speed', {})
    if speed.get('success'):
        lines += ['', 'Largest head speed on this path with every handle within the limit: '
                  '%.6f m/s (handle %d).' % (speed['head_speed'], speed['handle_index'])]
    return lines


def _calls_section(calls):
    """List the service calls from the bag's events: request received -> response sent."""
    lines = ['', '### Service calls the graph answered (from the bag)', '']
    if not calls:
        return lines + ['No service events in the bag (service_introspection off?).']
    lines += [_row('service', 'request received (UTC)', 'duration (s)', 'success', 'message'),
              _row('---', '---', '---', '---', '---')]
    for call in calls:
        seconds, nanoseconds = divmod(call['request_ns'], 1_000_000_000)
        lines.append(_row(call['service'], '%s.%03d' % (
            time.strftime('%H:%M:%S', time.gmtime(seconds)), nanoseconds // 1_000_000),
            '%.3f' % call['duration_s'], call['success'], call['message']))
    return lines


def _core_for_services(answers):
    core = {}
    if answers.contact is not None:
        core['coil_in_limit'] = 'time = %.6f s, benches %d and %d' % (
            answers.contact.time, answers.contact.bench_a, answers.contact.bench_b)
    if answers.pitch is not None:
        r = answers.pitch.best
        core['search_pitch'] = 'pitch = %.6f m (tol %g m)' % (
            r.answer, answers.config.pitch_tolerance)
    if answers.turnaround is not None:
        core['plan_turnaround'] = 'closed-form length %.6f m' % (
            answers.turnaround.curve.total_length)
    if answers.max_head_speed is not None:
        h = answers.max_head_speed
        core['max_head_speed'] = 'head speed = %.6f m/s, handle %d, t = %.6f s' % (
            h.head_speed, h.handle_index, h.time)
    return core


def write_summary(run_dir, answers, graph=None):
    """Write ``run_dir/summary.md``; return its path."""
    path = Path(run_dir) / 'summary.md'
    path.write_text(summary_text(answers, graph, run_dir=Path(run_dir).name), encoding='utf-8')
    return path


__all__ = ['GraphRecord', 'PAPER', 'compare', 'summary_text', 'write_summary']
