"""
What the main job's ROS graph did, as plain data (``GraphRecord``), and its section of summary.md.

``dragon_bringup.job_playback`` fills in a ``GraphRecord`` (the planner services' answers, the
playback, the bag's message counts and service calls, the animations, the path of the job's
own); ``graph_lines(answers, graph)`` puts it beside the pure cores' ``answers`` as markdown
(``summary.summary_text`` adds it).  Pure: no rclpy.  Units: m, s, m/s.
"""

from dataclasses import dataclass, field
import time

from .markdown_table import fmt, row

__all__ = ['GraphRecord', 'graph_lines']


@dataclass(frozen=True)
class GraphRecord:
    """
    What the ROS graph did (plain data, filled in by the main job's playback).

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


def graph_lines(answers, graph):
    """Return summary.md's section on the ROS graph: ``graph`` beside ``answers``."""
    lines = ['', '## The ROS graph', '',
             'Playback: %s.' % ', '.join('%s = %s' % kv for kv in graph.playback.items()), '',
             '### Planner services beside the pure cores', '',
             row('service', 'answer from the graph', 'pure core in this process'),
             row('---', '---', '---')]
    core = _core_for_services(answers)
    for name, fields in graph.services.items():
        shown = ', '.join('%s = %s' % (k, fmt(v) if isinstance(v, float) else v)
                          for k, v in fields.items())
        lines.append(row(name, shown or '(empty)', core.get(name, '')))
    lines += _route_section(graph)
    lines += ['', '### Bag `%s`' % graph.bag_path, '',
              row('topic', 'type', 'messages'), row('---', '---', '---')]
    for topic, (msgtype, count, *_) in sorted(graph.bag_counts.items()):
        lines.append(row(topic, msgtype, count))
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
    lines += [row('service', 'request received (UTC)', 'duration (s)', 'success', 'message'),
              row('---', '---', '---', '---', '---')]
    for call in calls:
        seconds, nanoseconds = divmod(call['request_ns'], 1_000_000_000)
        lines.append(row(call['service'], '%s.%03d' % (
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
