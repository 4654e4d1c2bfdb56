"""
The collision node: checks every frame of handle poses for contacts between non-adjacent benches.

Subscribes  handle_poses  geometry_msgs/PoseArray (keep last 1: always the newest frame)
            dragon_state  dragon_msgs/DragonState (only to attach scenario times to frames)
Publishes   contacts      dragon_msgs/ContactArray, one per checked frame, with the frame's stamp
            contact_events  dragon_msgs/ContactEvent, one per pair that began or ended touching
                          between two checked frames (``frame_check.contact_edges``)
            /diagnostics  1 Hz: frames checked, bad frames (WARN when new), frames passed over
                          (never checked: see below), last check time, contacts in the last frame
                          (WARN when any)

Every frame is checked while the node keeps up (a check takes about 0.7 ms for 223 benches);
when a frame arrives while another is being checked, only the newest waiting one is checked next
(keep last 1: contacts stay current instead of falling behind), and the frames passed over are
counted from the publisher's sequence numbers (``frames_passed_over`` on /diagnostics).

The benches are those of the graph's dragon (``dragon_ros.parameters.declare_dragon``: the same
read-only keys as every node, one shared YAML). A bad frame (undecodable, wrong number of poses,
NaN or inf, handles not one link apart) is counted and warned about (throttled) and skipped; the
next good frame is checked normally.
"""

from collections import OrderedDict
import time

from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import DRAGON
from dragon_msgs.msg import BenchContact, ContactArray, ContactEvent, DragonState
from dragon_ros import qos_overrides
from dragon_ros.cdr import CdrError, decode_pose_array, decode_state_time
from dragon_ros.diagnostics import collision_status, HARDWARE_ID, Updater
from dragon_ros.node_runner import FinishesWork, run
from dragon_ros.parameters import declare_dragon, ParameterTable, Setting
from dragon_ros.parameters import warn_unknown_overrides
from dragon_ros.publishing import publish, wait_acked
from dragon_ros.sequence_gaps import TopicGaps
from geometry_msgs.msg import PoseArray
import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from .frame_check import check_frame, contact_edges

# Keep last 1: when checking falls behind, stale frames are dropped, never queued.
NEWEST_FRAME_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                              reliability=ReliabilityPolicy.RELIABLE)
# Contacts as the frames they come from: a reliable writer overwrites what a stalled reader has
# not acknowledged once its history is full (keep-last 10 lost a recorder's contacts within
# 0.2 s at 50 Hz), and a volatile writer gives a reader that matches late (a recorder at
# start-up, or restarted) nothing published before. 500 frames of history, kept for late
# joiners, as the kinematics' poses and states; volatile readers only get new ones, as before.
CONTACTS_QOS = qos_overrides.publisher_profile('contacts')
NAME = 'collision'
WARN_PERIOD_S = 5.0
SCENARIO_TIMES_KEPT = 64


PARAMETERS = ParameterTable(Setting(
    'link_tolerance', 1e-3,
    'Largest accepted error (m) of a handle-to-handle distance against the bench geometry',
    1e-9, 1.0))


class CollisionNode(Node, FinishesWork):
    """Adapter between PoseArray frames and the collision core."""

    def __init__(self, **kwargs):
        super().__init__(NAME, **kwargs)
        dragon = declare_dragon(self, DRAGON, Dragon)
        self._geometry = dragon.geometry
        self._links = self._geometry.link_lengths()
        self._params = PARAMETERS.declare(self)
        self.bad_frames = 0
        self._frames_seen = TopicGaps()
        self._scenario_times = OrderedDict()
        # Check one frame of this dragon before subscribing: the first check's one-time costs
        # (imports, caches) then cost no frame of the playback.
        check_frame(dragon.coil_in().state(0.0).positions[:, 0, :], self._geometry)
        # Hot topics: the user may override their QoS (a bad override stops the start).
        self._contacts_pub = qos_overrides.publisher(self, ContactArray, 'contacts',
                                                     CONTACTS_QOS)
        self._events_pub = qos_overrides.publisher(
            self, ContactEvent, 'contact_events',
            qos_overrides.publisher_profile('contact_events'))
        self._touching = {}     # {(bench_a, bench_b): depth m} of the last checked frame
        # The state subscription first: when a frame's state and poses are both waiting, the
        # executor takes them in this order, so the frame's scenario time is known in time.
        qos_overrides.subscription(self, DragonState, 'dragon_state', self._on_state,
                                   NEWEST_FRAME_QOS, raw=True)
        qos_overrides.subscription(self, PoseArray, 'handle_poses', self._on_poses,
                                   NEWEST_FRAME_QOS, raw=True)
        warn_unknown_overrides(self)   # after the endpoints: their qos_overrides exist now
        PARAMETERS.watch(self, self._params)     # the tolerance applies from the next frame
        # Frames checked, duration of the last check (s), contacts and scenario time of the last.
        self._checked = {'frames': 0, 'seconds': None, 'contacts': 0, 'time': float('nan')}
        self._bad_reported = 0
        Updater(self, HARDWARE_ID).add('frame checks', self._status)
        self.get_logger().info('checking %d benches per frame' % self._geometry.n_benches)

    def _status(self):
        new, self._bad_reported = self.bad_frames - self._bad_reported, self.bad_frames
        c = self._checked
        return collision_status(c['frames'], self.bad_frames, new, c['seconds'], c['contacts'],
                                c['time'], self._frames_seen.lost, self._frames_seen.before_first)

    def _on_state(self, data):
        try:
            sec, nanosec, scenario_time = decode_state_time(data)
        except CdrError:
            return
        self._scenario_times[(sec, nanosec)] = scenario_time
        while len(self._scenario_times) > SCENARIO_TIMES_KEPT:
            self._scenario_times.popitem(last=False)

    def _bad_frame(self, why):
        self.bad_frames += 1
        self.get_logger().warning('skipped a bad frame (%d so far): %s' % (self.bad_frames, why),
                                  throttle_duration_sec=WARN_PERIOD_S)

    def _on_poses(self, data, info):
        # Keep-last 1: a frame that came while an earlier one was checked is replaced by the
        # newer one; the publisher's sequence numbers tell how many (on /diagnostics).
        self._frames_seen.observe(info.get('publication_sequence_number'))
        try:
            sec, nanosec, frame_id, positions, _ = decode_pose_array(data)
        except CdrError as error:
            self._bad_frame('undecodable PoseArray: %s' % error)
            return
        geometry = self._geometry
        if positions.shape[0] != geometry.n_handles:
            self._bad_frame('%d poses, expected %d handles' % (positions.shape[0],
                                                               geometry.n_handles))
            return
        if not np.all(np.isfinite(positions)):
            self._bad_frame('non-finite coordinates')
            return
        links = np.hypot(*np.diff(positions[:, :2], axis=0).T)
        error = np.abs(links - self._links)
        if error.max() > self._params.link_tolerance:
            worst = int(error.argmax())
            self._bad_frame('handles %d and %d are %.6f m apart, bench %d needs %.6f m: is the '
                            'bench geometry the same as the publisher’s?'
                            % (worst, worst + 1, links[worst], worst, self._links[worst]))
            return
        started = time.perf_counter()
        try:
            result = check_frame(positions[:, :2], geometry)
        except ValueError as error:
            self._bad_frame(str(error))
            return
        msg = self._to_msg(result, sec, nanosec, frame_id)
        self._checked.update(frames=self._checked['frames'] + 1, contacts=len(msg.contacts),
                             seconds=time.perf_counter() - started, time=msg.scenario_time)
        publish(self, self._contacts_pub, msg)
        self._publish_edges(result.depths, msg.header, msg.scenario_time)

    def _publish_edges(self, touching, header, scenario_time):
        """Publish a ContactEvent per pair that began or ended touching since the last frame."""
        began, ended = contact_edges(self._touching, touching)
        self._touching = touching
        for edge, changes in ((ContactEvent.BEGAN, began), (ContactEvent.ENDED, ended)):
            for a, b, depth in changes:
                publish(self, self._events_pub, ContactEvent(
                    header=header, scenario_time=scenario_time, edge=edge, bench_a=a,
                    bench_b=b, depth=depth))

    def _to_msg(self, result, sec, nanosec, frame_id):
        msg = ContactArray()
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        msg.header.frame_id = frame_id
        msg.scenario_time = self._scenario_times.get((sec, nanosec), float('nan'))
        msg.pairs_checked = int(result.pairs_checked)
        msg.min_clearance = float(result.min_clearance)
        for a, b, depth, normal, point in zip(result.bench_a.tolist(), result.bench_b.tolist(),
                                              result.depth.tolist(), result.normal.tolist(),
                                              result.point.tolist()):
            contact = BenchContact(bench_a=a, bench_b=b, depth=depth)
            contact.normal.x, contact.normal.y = normal
            contact.point.x, contact.point.y = point
            msg.contacts.append(contact)
        return msg

    def finish(self, executor, hurry):
        """After the stop: readers acknowledge the last contacts (``publishing.wait_acked``)."""
        if not wait_acked((self._contacts_pub, self._events_pub), hurry):
            self.get_logger().warning('stopped before every reader acknowledged the last contacts')


def main(args=None):
    """Run the collision node until SIGINT / SIGTERM (exit code 2: configuration error)."""
    return run(CollisionNode, NAME, args)


if __name__ == '__main__':
    raise SystemExit(main())
