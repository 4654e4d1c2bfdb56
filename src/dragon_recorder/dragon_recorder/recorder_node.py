"""
The recorder node (``recorder``): writes the graph's topics into a rosbag2 bag with ``rosbags``.

Subscribes with ``raw=True`` (CDR bytes, never deserialized) to every entry of ``topics``
(relative names: under ``-r __ns:=/dragon`` they are the graph's /dragon/... topics), RELIABLE and
KEEP_ALL so that no queue of ours drops a message, with the durability of the publisher (the
planner's plan is TRANSIENT_LOCAL, so the latest plan arrives even if it was published before the
recorder started). Each message is written from its callback with its RECEIVE time (system clock,
ns, as rmw reports it; ``ros2 bag record`` does the same), raised where needed so that stamps
never decrease in file order (see ``BagSink.write``); the header stamp stays inside the message
for anyone who wants the publisher's time.

Each message of a checked topic (all but the graph's own poses and states) must decode as its
type (``decode_check``); one that does not is kept out of the typed channel, written as
received onto ``<topic>/_undecodable`` (std_msgs/msg/UInt8MultiArray) and counted.

Publishes /diagnostics (1 Hz): messages written per topic, bytes, seconds since the last flush
(WARN when overdue), write errors (ERROR); and ``gaps``: per topic the messages lost between
received ones and those published before the first received one, from the publishers'
sequence numbers (``dragon_ros.sequence_gaps``), and those that did not decode (WARN when
any). The same report goes into the bag's metadata (custom_data ``dragon_recorder_gaps``,
JSON: per topic ``lost``, ``before_first``, ``undecodable``...) at every flush and at close, so
readers of the bag (``bag_reader``, the summary) see it too.

Parameters of the node:
  bag_path        bag directory; '' = dragon_bag_<UTC time> in the working directory
  storage         'mcap' (default) or 'sqlite3'
  overwrite       false: an existing bag_path is refused (exit code 2); true: an existing bag
                  directory is replaced (never a file or a directory with other content)
  topics          see recorder_topics (default handle_poses, dragon_state, contacts, planner/plan;
                  service calls: '<service>/_service_event', e.g. planner/coil_in_limit/...)
  flush_period_s  seconds between flushes to disk (0 = only at close); bounds a kill -9's loss
  drain_limit_s   longest wait (s) after SIGINT / SIGTERM for messages DDS already holds, once
                  they pause (default 2 s: within the start script's stop grace; a second
                  signal cuts it, also a backlog that does not pause)
The first four are read-only (a set at run time is refused with the reason: the bag is open);
flush_period_s and drain_limit_s apply at once when set at run time.

Only RELIABLE publishers are recorded (all of the graph's are): a RELIABLE subscription does not
match a BEST_EFFORT publisher.

SIGINT / SIGTERM (``dragon_ros.node_runner``, which then calls ``finish``): takes what DDS
already delivered, stops subscribing, closes the bag (metadata.yaml written, readable by
``rosbags.rosbag2.Reader``), logs messages per topic, exits 0.
SIGKILL: the data flushed so far is in the storage file but the bag lacks metadata.yaml; a
recorder started again on the same ``bag_path`` repairs it (``bag_paths.repair_bag``, readable
again) and records on into a sibling bag (``next_free_path``).

A full disk (``bag_writer.DiskFull``) ends the recording for good: one error line naming the bag
and the free space, the bag closed readable at its last complete chunk (``BagSink``), the
subscriptions dropped, /diagnostics ERROR (``<recorder>: bag``, published at once and waited for),
then the node stops itself (SIGTERM to its own process: the normal stop) and exits with
``EXIT_NO_RESTART`` (3), which the start script reads as "do not restart; the others go on":
a restart would meet the same full disk. A disk full before the first byte: the same line and
exit code, and no bag left behind.
"""

import json
import os
import signal
import sys
import time

from dragon_ros import qos_overrides
from dragon_ros.diagnostics import gaps_status, HARDWARE_ID, recorder_status, Updater
from dragon_ros.errors import ConfigError, EXIT_NO_RESTART
from dragon_ros.node_runner import FinishesWork, run
from dragon_ros.parameters import warn_unknown_overrides
from dragon_ros.sequence_gaps import GapTracker
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from .bag_paths import BagExistsError, is_unfinished_bag, next_free_path, repair_bag
from .bag_qos import offered_qos, subscription_qos
from .bag_writer import BagSink, DiskFull
from .decode_check import DecodeCheck, raw_channel, RAW_TYPE
from .drain import drain
from .recorder_settings import message_types, PARAMETERS, read_settings
from .service_events import bag_msgtype, ROS_TYPES_KEY

__all__ = ['DRAGON_KEY', 'GAPS_KEY', 'RecorderNode', 'main']

#: custom_data key of the bag's metadata: the dragon recorded (JSON of its keys).
DRAGON_KEY = 'dragon_description'
GAPS_KEY = 'dragon_recorder_gaps'
#: How long (s) the ERROR of a full disk waits for /diagnostics readers before the node stops.
ACKED_WAIT_S = 2.0


class RecorderNode(Node, FinishesWork):
    """Raw subscriptions feeding one BagSink; ``finish()`` drains, stops them, closes the bag."""

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        settings = read_settings(self)
        self.drain_limit_s = settings.drain_limit_s
        self._specs = settings.specs
        typestore, classes = message_types(self._specs)
        topics = {spec.name: self.resolve_topic_name(spec.name) for spec in self._specs}
        self._check = DecodeCheck(typestore, {topics[n]: c for n, c in classes.items()},
                                  {topics[s.name]: bag_msgtype(s.msgtype) for s in self._specs})
        #: Messages that did not decode as their topic's type, per topic (not in its channel).
        self.undecodable = {}
        self._sink = self._open_bag(settings, typestore)
        self.write_errors = 0
        #: The DiskFull that ended the recording for good (None while recording).
        self.ended = None
        self._stopping = False
        self.messages_received = 0
        self.bytes_written = 0
        self.gaps = GapTracker()
        self._reported_lost = 0
        self._flushed_at = time.monotonic()
        self._subscriptions_by_topic = {}
        self._subscribe(classes)
        warn_unknown_overrides(self)   # after the subscriptions: their qos_overrides exist now
        self._flush_timer = None
        self._set_flush_period(settings.flush_period_s)
        PARAMETERS.watch(self, settings.values, apply=self._apply)
        self._updater = updater = Updater(self, HARDWARE_ID)
        updater.add('bag', lambda: recorder_status(
            {c.topic: c.count for c in self._sink.counts()}, self.bytes_written,
            self.write_errors, time.monotonic() - self._flushed_at, self.flush_period_s,
            stopped=None if self.ended is None else str(self.ended)))
        updater.add('gaps', lambda: gaps_status(self.gaps.topics, self.undecodable))
        self.get_logger().info('recording %s into %s (%s)' % (
            ', '.join(sorted(self._subscriptions_by_topic)), self._sink.path, settings.storage))

    def _open_bag(self, settings, typestore):
        """
        Return the BagSink at ``settings.bag_path``, with the bag's custom data set.

        A bag left unfinished there (a recorder killed mid-run: kill -9, OOM) is repaired,
        readable again, and the recording goes on into a sibling bag instead of refusing (a
        supervisor restarts us with the same path).
        """
        bag_path = settings.bag_path
        if not settings.overwrite and is_unfinished_bag(bag_path):
            repair_bag(bag_path)
            resumed = next_free_path(bag_path)
            self.get_logger().warning('%s was left unfinished by a killed recorder: repaired it '
                                      '(readable again) and recording on into %s'
                                      % (bag_path, resumed))
            bag_path = resumed
        try:
            sink = BagSink(bag_path, typestore, settings.storage, settings.overwrite)
        except (BagExistsError, OSError) as error:
            raise ConfigError(str(error)) from None
        ros_types = {self.resolve_topic_name(spec.name): spec.msgtype for spec in self._specs
                     if bag_msgtype(spec.msgtype) != spec.msgtype}
        if ros_types:   # service events: their ROS type, for readers of the bag (rclpy...)
            sink.set_custom(ROS_TYPES_KEY, json.dumps(ros_types, sort_keys=True))
        sink.set_custom(DRAGON_KEY, json.dumps(settings.dragon.values()))
        return sink

    def _subscribe(self, classes):
        """Subscribe raw to every topic (``classes``: name -> message class); close if refused."""
        try:
            for spec in self._specs:
                topic = self.resolve_topic_name(spec.name)
                # qos_overrides.<topic>.subscription.* may change the profile (ros_qos).
                self._subscriptions_by_topic[topic] = qos_overrides.subscription(
                    self, classes[spec.name], spec.name,
                    self._callback(topic, bag_msgtype(spec.msgtype), spec.checked),
                    subscription_qos(spec),
                    raw=True,
                    event_callbacks=SubscriptionEventCallbacks(
                        incompatible_qos=self._on_incompatible(topic, spec),
                        use_default_callbacks=False))
        except Exception as error:  # noqa: B902  close the empty bag before refusing
            self._sink.close()
            raise ConfigError('cannot subscribe: %s' % error) from None

    @property
    def drained_subscriptions(self):
        """Return the subscriptions a drain at the stop empties (``drain``)."""
        return tuple(self._subscriptions_by_topic.values())

    @property
    def bag_path(self):
        """Return the bag directory being written."""
        return self._sink.path

    def _on_incompatible(self, topic, spec):
        def on_incompatible(status):
            # The graph's own publishers always match; this is someone else's publisher.
            policy = qos_overrides.policy_name(status)
            remedy = ''
            if policy == 'DURABILITY' and spec.transient_local:
                remedy = (' It publishes volatile: to record it instead, give the topic as '
                          "'%s:%s:volatile'." % (spec.name, spec.msgtype))
            self.get_logger().warning(
                'a publisher on %s offers QoS incompatible with the recording (%s); its messages '
                'are NOT recorded.%s' % (topic, policy, remedy))
        return on_incompatible

    def _set_flush_period(self, seconds):
        self.flush_period_s = seconds
        if self._flush_timer is not None:
            self.destroy_timer(self._flush_timer)
        self._flush_timer = self.create_timer(seconds, self._flush) if seconds > 0.0 else None

    def _apply(self, changed, _):
        """flush_period_s and drain_limit_s apply at once (rclpy refuses the read-only ones)."""
        if 'flush_period_s' in changed:
            self._set_flush_period(float(changed['flush_period_s']))
            self.get_logger().info('flush_period_s is now %g s' % changed['flush_period_s'])
        if 'drain_limit_s' in changed:
            self.drain_limit_s = float(changed['drain_limit_s'])

    def _flush(self):
        if self.ended is not None:
            return
        self._sink.set_custom(GAPS_KEY, self._loss_report())
        try:
            self._sink.flush()
        except DiskFull as full:
            self._end_for_good(full)
            return
        except Exception as error:  # noqa: B902  a failed flush must not end the recording
            self.write_errors += 1
            self.get_logger().error('could not flush %s: %s' % (self._sink.path, error),
                                    throttle_duration_sec=5.0)
            return
        self._flushed_at = time.monotonic()
        lost = self.gaps.lost()
        if lost > self._reported_lost:
            self.get_logger().warning(
                "messages lost before they reached the recorder: %s (publishers' sequence "
                'numbers skipped; a publisher with a deeper history, or a faster disk, keeps '
                'them)' % self._loss_report(), throttle_duration_sec=5.0)
            self._reported_lost = lost

    def _loss_report(self):
        """JSON: per topic the sequence gaps and the messages that did not decode."""
        report = {topic: gaps.as_dict() for topic, gaps in self.gaps.topics.items()}
        for topic, count in self.undecodable.items():
            report.setdefault(topic, {})['undecodable'] = count
        return json.dumps(report, sort_keys=True)

    def _callback(self, topic, msgtype, checked):
        def on_message(data, info):
            self.messages_received += 1
            self.gaps.observe(topic, info.get('publication_sequence_number'))
            stamp = info.get('received_timestamp') or time.time_ns()
            problem = self._check.problem(topic, data) if checked else None
            channel, channel_type = (topic, msgtype) if problem is None else (
                raw_channel(topic), RAW_TYPE)
            try:
                if problem is not None:
                    self._undecodable(topic, problem)
                    data = self._check.wrap(data)
                qos = () if self._sink.has_topic(channel) else offered_qos(
                    self.get_publishers_info_by_topic(topic))
                self._sink.write(channel, channel_type, stamp, data, qos)
                self.bytes_written += len(data)
            except DiskFull as full:
                self._end_for_good(full)
            except Exception as error:  # noqa: B902  a bad write must not end the recording
                self.write_errors += 1
                self.get_logger().error('could not write a message of %s: %s' % (topic, error))
        return on_message

    def _undecodable(self, topic, problem):
        self.undecodable[topic] = self.undecodable.get(topic, 0) + 1
        self.get_logger().warning(
            'a message on %s does not decode as its type (%s): kept on %s, not in %s (%d so far)'
            % (topic, problem, raw_channel(topic), topic, self.undecodable[topic]),
            throttle_duration_sec=5.0)

    def _end_for_good(self, full):
        """End the recording on a full disk: say so once, unsubscribe, report ERROR, stop."""
        if self.ended is not None:
            return
        self.ended = full
        self.get_logger().error('%s; not restarting: a restart would meet the same full disk '
                                '(free space, then start again); the other nodes go on' % full)
        self._unsubscribe()
        self._updater.publish(wait_acked_s=ACKED_WAIT_S)   # the ERROR, before the node goes
        if not self._stopping:
            os.kill(os.getpid(), signal.SIGTERM)   # the normal stop: finish, then exit

    def _unsubscribe(self):
        for subscription in self._subscriptions_by_topic.values():
            self.destroy_subscription(subscription)
        self._subscriptions_by_topic.clear()
        if self._flush_timer is not None:
            self.destroy_timer(self._flush_timer)
            self._flush_timer = None

    def finish(self, executor, hurry):
        """
        Take what DDS already delivered, then close the bag (``node_runner``: after the stop).

        The signals are flags by then, not KeyboardInterrupt, so the context stays valid while
        the drain runs (and the summary can still reach /rosout); ``hurry`` (a second SIGINT /
        SIGTERM) cuts the drain short.
        """
        self._stopping = True
        try:
            drained = drain(self, executor, hurry, limit_s=self.drain_limit_s)
            self.get_logger().info('took %d messages already received after the stop signal'
                                   % drained)
        except ExternalShutdownException:
            pass
        finally:
            self.close()

    def close(self):
        """Stop subscribing, close the bag, log the summary; return the TopicCount list."""
        self._unsubscribe()
        self._sink.set_custom(GAPS_KEY, self._loss_report())
        try:
            counts = self._sink.close()
        except DiskFull as full:   # the index at close did not fit: the bag is readable still
            self._stopping = True
            self._end_for_good(full)
            counts = self._sink.counts()
        lines = ['  %s (%s): %d' % (c.topic, c.msgtype, c.count) for c in counts]
        summary = 'closed bag %s: %d messages%s%s\n  gaps: %s' % (
            self._sink.path, sum(c.count for c in counts), ', write errors %d' % self.write_errors
            if self.write_errors else '', ''.join('\n' + line for line in lines),
            self._loss_report())
        self.get_logger().info(summary)
        return counts


def main(args=None):
    """
    Run the recorder until SIGINT / SIGTERM; return the exit code.

    0 after a stop, 2 for a configuration error, ``EXIT_NO_RESTART`` (3) when a full disk ended
    the recording (see the module docstring).
    """
    built = []

    def factory():
        built.append(RecorderNode())
        return built[-1]
    try:
        code = run(factory, 'recorder', args, node_type=RecorderNode)
    except DiskFull as full:   # before the first byte: no bag, no node to report from
        print('recorder: %s; not restarting: a restart would meet the same full disk'
              % full, file=sys.stderr, flush=True)
        return EXIT_NO_RESTART
    if code == 0 and built and built[-1].ended is not None:
        # The last line, for whoever shows only that (the start script's reason).
        print('recorder: ended for good: %s' % built[-1].ended, file=sys.stderr, flush=True)
        return EXIT_NO_RESTART
    return code


if __name__ == '__main__':
    sys.exit(main())
