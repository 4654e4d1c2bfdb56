"""
Diagnostics of the dragon's nodes: diagnostic_msgs/DiagnosticArray on ``/diagnostics`` at 1 Hz.

There is no ``diagnostic_updater`` wheel, so this is a small one of our own, after its model:
an ``Updater`` holds named tasks; each task returns ``(level, message, {key: value})`` and
becomes one DiagnosticStatus named ``<node>: <task>`` with the node's ``hardware_id``. A task
that raises reports ERROR with the exception instead of stopping the node. The timer runs on a
steady clock (diagnostics keep coming while a simulated clock is paused); the header stamp is
the node clock. ``/diagnostics`` is absolute, as every ROS 2 stack expects it.

The content of each node is computed by the small pure functions below (levels and reasons
tested without ROS): ``rate_status`` (kinematics), ``collision_status``, ``services_status``
(planner), ``recorder_status`` and ``gaps_status`` (the recorder), ``servers_status`` (the
viewer: where to watch, which the start script and the main job read back with
``viewer_addresses``); ``RateMeter`` and ``CallStats`` count for them.
"""

import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.qos import QoSProfile, ReliabilityPolicy

from .namesakes import identity, NamesakeWatch
from .publishing import publish
from .qos_overrides import incompatibilities

__all__ = ['CallStats', 'DIAGNOSTICS_QOS', 'ERROR', 'HARDWARE_ID', 'OK', 'RateMeter', 'Updater',
           'SERVERS_TASK', 'WARN', 'collision_status', 'gaps_status', 'qos_status',
           'rate_status', 'recorder_status', 'servers_status', 'services_status',
           'viewer_addresses']

OK, WARN, ERROR = 0, 1, 2
# The simulated device every node of the graph reports on.
HARDWARE_ID = 'bench_dragon'
LEVEL_NAMES = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR'}
PERIOD_S = 1.0
RATE_WARN_SHARE = 0.9
DIAGNOSTICS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: The viewer's task that says where to watch: status '<viewer>: servers'.
SERVERS_TASK = 'servers'


class Updater:
    """
    Publish the statuses of named tasks on /diagnostics every ``period_s`` (steady clock).

    Every status carries the node's identity (``namesakes.identity``: name, host, pid), and a
    task 'namesakes' reports ERROR while another process with the node's name is heard.
    """

    def __init__(self, node, hardware_id, period_s=PERIOD_S):
        self._node = node
        self.hardware_id = hardware_id
        self._identity = identity(node)
        self._tasks = []
        self._publisher = node.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self._timer = node.create_timer(period_s, self.publish,
                                        callback_group=MutuallyExclusiveCallbackGroup(),
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.namesakes = NamesakeWatch(node, DIAGNOSTICS_QOS)
        self.add('namesakes', self.namesakes.status)
        self.add('qos', lambda: qos_status(incompatibilities(node)))

    def add(self, name, task):
        """Add ``task() -> (level, message, {key: value})`` under ``name``."""
        self._tasks.append((name, task))

    def statuses(self):
        """Run every task now; return the DiagnosticStatus messages."""
        out = []
        for name, task in self._tasks:
            try:
                level, message, values = task()
            except Exception as error:  # noqa: B902 - a broken task must not stop the node
                level, message, values = ERROR, 'diagnostic task failed: %s: %s' % (
                    type(error).__name__, error), {}
            out.append(DiagnosticStatus(
                level=bytes([level]), name='%s: %s' % (self._node.get_name(), name),
                message=message, hardware_id=self.hardware_id,
                values=[KeyValue(key=str(k), value=_text(v)) for k, v in values.items()]
                + [KeyValue(key=k, value=v) for k, v in self._identity.items()]))
        return out

    def publish(self, wait_acked_s=0.0):
        """
        Publish one DiagnosticArray with every task's status.

        ``wait_acked_s`` > 0: then wait up to that long (s) until every reader has it (a node
        about to stop says why first).
        """
        array = DiagnosticArray(status=self.statuses())
        array.header.stamp = self._node.get_clock().now().to_msg()
        publish(self._node, self._publisher, array)
        if wait_acked_s > 0.0:
            from rclpy.duration import Duration
            self._publisher.wait_for_all_acked(Duration(nanoseconds=int(wait_acked_s * 1e9)))


def _text(value):
    if isinstance(value, float):
        return '%.6g' % value
    return str(value)


class RateMeter:
    """Count events (frames published); ``rate_hz()`` since the previous call (steady clock)."""

    def __init__(self):
        self.count = 0
        self._lock = threading.Lock()
        self._since = (time.monotonic(), 0)

    def tick(self):
        """Count one event."""
        with self._lock:
            self.count += 1

    def rate_hz(self):
        """Events per second since the previous call (or since creation)."""
        now = time.monotonic()
        with self._lock:
            then, count = self._since
            self._since = (now, self.count)
            return (self.count - count) / max(now - then, 1e-9)


class CallStats:
    """Per service: requests served, refused, timed out, and the last duration (s)."""

    def __init__(self, names):
        self._lock = threading.Lock()
        self.stats = {name: {'served': 0, 'refused': 0, 'timed_out': 0, 'last_s': None}
                      for name in names}

    def record(self, name, outcome, seconds):
        """Count one call of ``name``: ``outcome`` 'served', 'refused' or 'timed_out'."""
        with self._lock:
            entry = self.stats[name]
            entry[outcome] += 1
            entry['last_s'] = seconds

    def snapshot(self):
        """Return a copy of the counters, by service."""
        with self._lock:
            return {name: dict(entry) for name, entry in self.stats.items()}


def rate_status(requested_hz, achieved_hz, frames, subscribers, state='playing'):
    """
    Kinematics: WARN when the achieved rate is below 90 % of the requested one while playing.

    ``state``: 'playing', 'holding' (first frame held for discovery), 'finished' (t_end reached,
    stop_at_end), 'holding the final pose' (t_end reached, still publishing at the rate),
    'paused' (time_scale 0, publishing the same pose at the rate) or an error text (the chain
    could not be placed: ERROR).

    >>> rate_status(100.0, 85.0, 10, 2)[:2]
    (1, 'publishing at 85 Hz, below 90 % of the requested 100 Hz')
    """
    values = {'requested_hz': requested_hz, 'achieved_hz': achieved_hz,
              'frames_published': frames, 'pose_subscribers': subscribers}
    if state == 'holding':
        return OK, 'holding the first frame until the subscribers have matched', values
    if state == 'finished':
        return OK, 'playback reached t_end; not publishing', values
    held = {'playing': '', 'holding the final pose': '; playback reached t_end, holding the '
            'final pose', 'paused': '; paused (time_scale 0), holding the pose'}.get(state)
    if held is None:
        return ERROR, state, values
    if achieved_hz < RATE_WARN_SHARE * requested_hz:
        return WARN, 'publishing at %.3g Hz, below %d %% of the requested %.3g Hz%s' % (
            achieved_hz, round(100 * RATE_WARN_SHARE), requested_hz, held), values
    return OK, 'publishing at %.3g Hz (%.3g Hz requested)%s' % (
        achieved_hz, requested_hz, held), values


def collision_status(frames_checked, bad_frames, new_bad_frames, last_check_s, contacts,
                     last_scenario_time, frames_passed_over=0, frames_before_first=0):
    """
    Collision: WARN while bad frames arrive or benches touch in the last frame, else OK.

    ``frames_passed_over``: frames published but never checked (the node was busy with an
    earlier one and took the newest); ``frames_before_first``: published before the node's
    first frame (before it started or matched).

    >>> collision_status(10, 3, 1, 0.001, 0, 5.0)[:2]
    (1, '1 bad frame(s) skipped since the last report (3 in all)')
    """
    values = {'frames_checked': frames_checked, 'bad_frames': bad_frames,
              'frames_passed_over': frames_passed_over,
              'frames_before_first': frames_before_first,
              'last_check_ms': 1e3 * last_check_s if last_check_s is not None else '-',
              'contacts_in_last_frame': contacts, 'last_scenario_time_s': last_scenario_time}
    if new_bad_frames:
        return WARN, '%d bad frame(s) skipped since the last report (%d in all)' % (
            new_bad_frames, bad_frames), values
    if contacts:
        return WARN, '%d bench contact(s) in the last frame' % contacts, values
    if not frames_checked:
        return OK, 'waiting for frames', values
    return OK, 'no contact in the last frame', values


def services_status(stats, busy):
    """
    Planner: WARN when a request timed out since the last report, else OK; counts per service.

    ``stats``: CallStats.snapshot(); ``busy``: names of the workers still running.
    """
    values, served, timed_out = {}, 0, 0
    for name, entry in stats.items():
        for key in ('served', 'refused', 'timed_out'):
            values['%s.%s' % (name, key)] = entry[key]
        values[name + '.last_duration_s'] = entry['last_s'] if entry['last_s'] is not None \
            else '-'
        served += entry['served']
        timed_out += entry['timed_out']
    values['workers_busy'] = ', '.join(sorted(busy)) or '-'
    message = '%d requests served, %d timed out%s' % (
        served, timed_out, '; busy: ' + ', '.join(sorted(busy)) if busy else '')
    return (WARN if timed_out else OK), message, values


def recorder_status(counts, bytes_written, write_errors, since_flush_s, flush_period_s,
                    stopped=None):
    """
    Report on the recorder: ERROR after a failed write, WARN when a flush is overdue, else OK.

    Overdue: no flush for 3 flush periods. ``stopped``: why the recording ended for good (a
    full disk): ERROR with that reason.

    ``counts``: {topic: messages written}; ``since_flush_s``: seconds since the last flush.

    >>> recorder_status({'/a': 3}, 10, 0, 0.5, 1.0, stopped='the disk is full')[:2]
    (2, 'recording stopped: the disk is full')
    """
    values = {'messages.' + topic: count for topic, count in counts.items()}
    values.update(bytes_written=bytes_written, write_errors=write_errors,
                  seconds_since_flush=since_flush_s)
    if stopped:
        return ERROR, 'recording stopped: %s' % stopped, values
    if write_errors:
        return ERROR, '%d message(s) could not be written' % write_errors, values
    if flush_period_s > 0.0 and since_flush_s > 3 * flush_period_s:
        return WARN, 'no flush for %.3g s (flush_period_s %g)' % (
            since_flush_s, flush_period_s), values
    return OK, '%d messages written' % sum(counts.values()), values


def gaps_status(topics, undecodable=None):
    """
    Report the recorder's gaps: WARN while a topic lost messages, or had some that did not decode.

    ``topics``: {topic: counts with ``lost`` and ``before_first``} (``sequence_gaps``);
    ``undecodable``: {topic: messages that did not decode as its type} (kept off its channel).

    >>> from types import SimpleNamespace as Gaps
    >>> gaps_status({'/a': Gaps(lost=2, before_first=0)})[:2]
    (1, 'messages lost (never received): /a 2')
    >>> gaps_status({}, {'/p': 6})[:2]
    (1, 'messages that do not decode as their type (on <topic>/_undecodable): /p 6')
    """
    undecodable = {t: n for t, n in (undecodable or {}).items() if n}
    values = {}
    for topic, gaps in sorted(topics.items()):
        values['lost.' + topic] = gaps.lost
        values['before_first.' + topic] = gaps.before_first
    for topic, count in sorted(undecodable.items()):
        values['undecodable.' + topic] = count
    lost = {t: g.lost for t, g in topics.items() if g.lost}
    early = {t: g.before_first for t, g in topics.items() if g.before_first}
    said = []
    if lost:
        said.append('messages lost (never received): %s' % _counts(lost))
    if undecodable:
        said.append('messages that do not decode as their type (on <topic>/_undecodable): %s'
                    % _counts(undecodable))
    if said:
        return WARN, '; '.join(said), values
    if early:
        return WARN, 'messages published before the first recorded one (not in this bag): ' \
            '%s' % _counts(early), values
    return OK, 'no message lost', values


def _counts(by_topic):
    return ', '.join('%s %d' % kv for kv in sorted(by_topic.items()))


def qos_status(problems):
    """
    Any node: ERROR while one of its endpoints met incompatible QoS (nothing flows), else OK.

    >>> qos_status([])[:2]
    (0, 'every endpoint matched with compatible QoS')
    """
    if problems:
        return ERROR, problems[-1], {'incompatible_qos_events': len(problems)}
    return OK, 'every endpoint matched with compatible QoS', {}


def servers_status(page_url, foxglove_url):
    """
    Viewer: where to watch, OK; the values ``page_url`` and ``foxglove_url`` are for programs.

    >>> servers_status('http://127.0.0.1:8766/', 'ws://127.0.0.1:8765')[2]['foxglove_url']
    'ws://127.0.0.1:8765'
    """
    return OK, 'page %s, Foxglove WebSocket %s' % (page_url, foxglove_url), {
        'page_url': page_url, 'foxglove_url': foxglove_url}


def viewer_addresses(array):
    """
    Return the viewers' addresses in a DiagnosticArray: [{key: text}] of each 'servers' status.

    Each dict holds ``page_url``, ``foxglove_url`` and the identity of the viewer that sent it
    (``node``, ``host``, ``pid``, ``started``: ``namesakes.identity``).
    """
    found = []
    for status in array.status:
        values = {kv.key: kv.value for kv in status.values}
        if (status.name.endswith(': ' + SERVERS_TASK) and 'page_url' in values
                and 'foxglove_url' in values):
            found.append(values)
    return found
