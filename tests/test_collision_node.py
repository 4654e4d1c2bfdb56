"""
The collision node as a separate process survives bad frames and checks the next good one.

Frames are built here from the kinematics core and published as PoseArray; bad frames are
hand-made serialized bytes and malformed messages.
"""

import math

from graph_helpers import wait_for, wait_for_node, watch_diagnostic
from liveness import liveness_s
import numpy as np
import pytest

pytestmark = pytest.mark.graph


def _pose_array(positions, stamp_sec=0):
    from geometry_msgs.msg import Pose, PoseArray
    msg = PoseArray()
    msg.header.frame_id = 'dragon'
    msg.header.stamp.sec = stamp_sec
    for x, y in np.asarray(positions, dtype=float).tolist():
        pose = Pose()
        pose.position.x, pose.position.y = x, y
        pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def test_bad_frames_are_skipped_and_good_frames_checked(processes, ros_node):
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    node, executor = ros_node
    proc = processes('dragon_collision', 'collision_node')
    assert wait_for_node(node, 'collision', executor=executor), proc.output()
    pub = node.create_publisher(PoseArray, '/dragon/handle_poses', 10)
    contacts = []
    node.create_subscription(ContactArray, '/dragon/contacts', contacts.append, 10)
    assert wait_for(lambda: pub.get_subscription_count() > 0, liveness_s(0.3), executor)

    good = coil_in().state(np.array([100.0])).positions[:, 0, :]
    nan_frame = good.copy()
    nan_frame[17, 0] = math.nan
    inf_frame = good.copy()
    inf_frame[3, 1] = math.inf
    bad_frames = [_pose_array(good[:100]), _pose_array([]), _pose_array(nan_frame),
                  _pose_array(inf_frame), _pose_array(np.vstack([good, good[:1]])),
                  _pose_array(np.repeat(good[:1], 224, axis=0))]
    # The node keeps only the newest frame (keep last 1): each bad frame is published once the
    # one before has been counted (its /diagnostics report bad_frames), or a later one could
    # replace it unseen on a busy machine.
    counted, _ = watch_diagnostic(node, 'collision: frame checks', 'bad_frames')
    for stamp, msg in enumerate(bad_frames, start=1):
        msg.header.stamp.sec = stamp
        pub.publish(msg)
        assert wait_for(lambda: counted and counted[-1] >= stamp, liveness_s(0.3), executor), \
            (stamp, counted[-3:], proc.output())
    pub.publish(_pose_array(good, stamp_sec=100))
    assert wait_for(lambda: any(c.header.stamp.sec == 100 for c in contacts), liveness_s(0.3),
                    executor), proc.output()
    assert proc.popen.poll() is None, 'the collision node died:\n' + proc.output()
    result = next(c for c in contacts if c.header.stamp.sec == 100)
    # At t = 100 s of the base coil-in nothing touches: ring neighbours are ~0.25 m apart.
    assert result.contacts == [] and 0.0 < result.min_clearance < 0.55
    assert result.pairs_checked > 0
    # Wrong counts, NaN, inf, duplicates: none of them is checked, all are counted and warned.
    stamps = {c.header.stamp.sec for c in contacts}
    assert not stamps & set(range(1, len(bad_frames) + 1)), 'a malformed frame was checked'
    assert max(counted) == len(bad_frames), counted
    assert 'bad frame' in proc.output()


def test_every_published_frame_is_checked_or_counted_as_passed_over(processes, ros_node):
    """
    #24: at 50 Hz every frame of the playback is either checked or reported passed over.

    The poses and contacts are read here transient local (both publishers keep 500 for late
    joiners), so this reader sees every frame published and every contact; each frame without
    a contact of its stamp must be one the collision node counted on /diagnostics.
    """
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    node, executor = ros_node
    keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    collision = processes('dragon_collision', 'collision_node', namespace='/every_frame')
    assert wait_for_node(node, 'collision', '/every_frame', executor=executor), \
        collision.output()
    stamps = lambda m: (m.header.stamp.sec, m.header.stamp.nanosec)   # noqa: E731
    frames, checked = [], set()
    node.create_subscription(PoseArray, '/every_frame/handle_poses',
                             lambda m: frames.append(stamps(m)), keep_all)
    node.create_subscription(ContactArray, '/every_frame/contacts',
                             lambda m: checked.add(stamps(m)), keep_all)
    passed, sub = watch_diagnostic(node, 'collision: frame checks', 'frames_passed_over')
    before, sub2 = watch_diagnostic(node, 'collision: frame checks', 'frames_before_first')
    # 4 s of playback at 50 Hz (200 frames), held until the collision node reads.
    kinematics = processes('dragon_kinematics', 'kinematics_node', '-p', 'publish_rate_hz:=50.0',
                           '-p', 't_start:=0.0', '-p', 't_end:=40.0', '-p', 'time_scale:=10.0',
                           '-p', "wait_for_readers:=['collision']", namespace='/every_frame')
    assert wait_for(lambda: 'reached t_end' in kinematics.output(), liveness_s(1.0), executor), \
        kinematics.output()
    total = lambda: len(frames)   # noqa: E731
    # The last report of the collision node covers every frame once it has checked the last.
    assert wait_for(lambda: total() and set(frames) - checked == set() or (
        passed and before and len(set(frames) - checked) == passed[-1] + before[-1]),
        liveness_s(0.3), executor), (total(), len(checked), passed[-3:], before[-3:])
    assert len(frames) >= 20, 'too few frames to say anything: %d' % len(frames)
    print('every frame: %d published, %d checked, passed over %s' % (
        len(frames), len(set(frames) & checked), passed[-1:] or [0]))
    node.destroy_subscription(sub)
    node.destroy_subscription(sub2)


def test_contact_events_are_the_edges_of_the_touching_pairs(processes, ros_node):
    """
    contact_events: a BEGAN per pair that starts touching, an ENDED per pair that stops.

    Frames of the contest's coil-in around its first contact (412.473838 s, the head bench and
    bench 8), then one far before it (a restarted playback): the pairs that touch in each frame
    come from shapely polygons here (tests/shapely_benches.py), and the events must be their
    differences frame to frame, in the frame where each change is first seen.
    """
    from dragon_kinematics.bench import BenchGeometry
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.msg import ContactArray, ContactEvent
    from geometry_msgs.msg import PoseArray
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from shapely_benches import touching_pairs
    node, executor = ros_node
    proc = processes('dragon_collision', 'collision_node')
    assert wait_for_node(node, 'collision', executor=executor), proc.output()
    pub = node.create_publisher(PoseArray, '/dragon/handle_poses', 10)
    contacts, events = [], []
    node.create_subscription(ContactArray, '/dragon/contacts', contacts.append, 10)
    node.create_subscription(ContactEvent, '/dragon/contact_events', events.append, QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert wait_for(lambda: pub.get_subscription_count() > 0, liveness_s(0.3), executor)
    times = [412.4, 412.48, 412.6, 100.0]
    frames = coil_in().state(np.array(times)).positions[:, :, :]
    expected, before = [], set()
    for stamp, k in enumerate(range(len(times)), start=1):
        pairs = set(touching_pairs(frames[:, k, :], BenchGeometry()))
        expected += [(stamp, ContactEvent.BEGAN) + p for p in sorted(pairs - before)]
        expected += [(stamp, ContactEvent.ENDED) + p for p in sorted(before - pairs)]
        before = pairs
        # One frame at a time: the node checks only the newest waiting frame (keep last 1).
        pub.publish(_pose_array(frames[:, k, :], stamp_sec=stamp))
        assert wait_for(lambda: any(c.header.stamp.sec == stamp for c in contacts),
                        liveness_s(0.3), executor), proc.output()
    assert (0, 8) in {e[2:] for e in expected}        # the head bench meets bench 8
    assert wait_for(lambda: len(events) >= len(expected), liveness_s(0.3), executor), events
    executor.spin_once(timeout_sec=0.2)
    got = [(e.header.stamp.sec, e.edge, e.bench_a, e.bench_b) for e in events]
    assert got == expected
    depth = {(c.header.stamp.sec, k.bench_a, k.bench_b): k.depth for c in contacts
             for k in c.contacts}
    for e in events:     # a BEGAN carries the depth of its frame, an ENDED that of the last one
        frame = e.header.stamp.sec - (e.edge == ContactEvent.ENDED)
        assert e.depth == depth[frame, e.bench_a, e.bench_b] > 0.0
