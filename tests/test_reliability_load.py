"""
Load: the kinematics node at its maximum publishing rate, with collision and recorder.

``make test`` runs it for 10 s, ``make soak`` (DRAGON_SOAK=1) for 60 s: the checks are the same.

Checks, and reports in this run's reliability figures (reliability_helpers):
  * the collision node keeps up or skips only stale frames (keep last 1): the contacts it
    publishes are for published frames, in publishing order, and while frames still come it
    checks one at least as new as the newest frame this process had at the end of the load
    (not the very last frame: samples in flight when the publisher exits can be lost with it);
  * its memory stays bounded (VmRSS from /proc/<pid>/status after warm-up and at the end);
  * the recorder records every message: the frames published (every stamp seen by anyone: this
    process's subscriber, the bag, the collision node's answers) are all in the bag, and each
    recorded frame has its dragon_state as well (both carry the frame's stamp);
  * the pose -> contacts latency (ContactArray stamp = the frame's stamp, taken by the kinematics
    node at publish time; latency = arrival here - stamp), p50 and p99 reported.
"""

import os
import time

from graph_helpers import NAMESPACE as NS, RosProcess, wait_for, wait_for_node
from liveness import liveness_s
import numpy as np
import pytest
from reliability_helpers import header_stamp, is_alive, read_bag, record_figure, rss_kib
from reliability_helpers import RosSession

pytestmark = [pytest.mark.graph, pytest.mark.load]

LOAD_S = 60.0 if os.environ.get('DRAGON_SOAK') == '1' else 10.0
WARM_UP_S = 5.0
# Bound on the collision node's growth over the run (KiB): frames are not kept, so anything
# near this would be a leak.
RSS_GROWTH_BOUND_KIB = 50 * 1024


def _seconds(stamp):
    return stamp[0] + 1e-9 * stamp[1]


def _subscribed(node, topic, name):
    return any(info.node_name == name for info in node.get_subscriptions_info_by_topic(topic))


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    """
    Run the graph at the maximum rate once for the module; return what was seen and recorded.

    Keys: published (set of pose frame stamps seen anywhere), poses (stamps received here),
    contacts ([(arrival s, stamp)] received here), bag_poses, bag_states, bag_contacts (stamps
    in the bag), messages (the bag), rss_start / rss_end ({executable: KiB}), run_s.
    """
    from dragon_msgs.msg import ContactArray
    from geometry_msgs.msg import PoseArray
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    bag = str(tmp_path_factory.mktemp('load') / 'load_bag')
    session = RosSession('load_observer')
    procs = []
    try:
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        poses, contacts = [], []
        session.node.create_subscription(
            PoseArray, NS + '/handle_poses', lambda data: poses.append(header_stamp(data)), qos,
            raw=True)
        session.node.create_subscription(
            ContactArray, NS + '/contacts',
            lambda data: contacts.append((time.time(), header_stamp(data))), qos, raw=True)
        recorder = RosProcess('dragon_recorder', 'recorder_node', '-p', 'bag_path:=' + bag)
        collision = RosProcess('dragon_collision', 'collision_node')
        procs += [recorder, collision]
        for name, proc in (('recorder', recorder), ('collision', collision)):
            assert wait_for_node(session.node, name, executor=session.executor), proc.output()
        # The recorder appears in the graph before its subscriptions exist: wait for those.
        for topic in ('handle_poses', 'dragon_state', 'contacts'):
            assert wait_for(lambda: _subscribed(session.node, NS + '/' + topic, 'recorder'),
                            liveness_s(0.3), session.executor), recorder.output()
        # Subscribers first, and the kinematics node holds its first frame until all three of
        # them (this observer, the recorder, the collision node) have matched its publisher, so
        # that the recorder has the run from its first frame.
        kinematics = RosProcess('dragon_kinematics', 'kinematics_node',
                                '-p', 'publish_rate_hz:=2000.0', '-p', 'min_subscribers:=3')
        procs.insert(0, kinematics)
        assert wait_for(lambda: poses, liveness_s(3.0), session.executor), kinematics.output()
        started = time.monotonic()
        session.spin_for(WARM_UP_S)
        rss_start = {p.name: rss_kib(p.pid) for p in procs}
        session.spin_for(LOAD_S - WARM_UP_S)
        rss_end = {p.name: rss_kib(p.pid) for p in procs}
        assert all(is_alive(p) for p in procs), [p.output()[-2000:] for p in procs]
        # Caught up while frames still come: a frame at least as new as the newest seen here.
        reference = max(poses, key=_seconds)
        caught_up = wait_for(lambda: any(_seconds(stamp) >= _seconds(reference)
                                         for _, stamp in contacts[-50:]),
                             liveness_s(0.5), session.executor)
        kinematics.interrupt()
        run_s = time.monotonic() - started
        # Let the last frames and their contacts arrive (a loaded machine can take seconds to
        # work off the backlog), then close the bag.
        session.spin_for(0.5)
        newest = max(poses, key=_seconds)
        wait_for(lambda: any(stamp == newest for _, stamp in contacts), liveness_s(0.5),
                 session.executor)
        for proc in (collision, recorder):
            code, _, output = proc.interrupt()
            assert code == 0, output[-2000:]
    finally:
        for proc in procs:
            proc.stop()
        session.close()

    messages = read_bag(bag)
    result = {
        'messages': messages, 'poses': poses, 'contacts': contacts, 'run_s': run_s,
        'rss_start': rss_start, 'rss_end': rss_end, 'reference': reference,
        'caught_up': caught_up,
        'bag_poses': [header_stamp(raw) for _, raw in messages.get(NS + '/handle_poses', [])],
        'bag_states': [header_stamp(raw) for _, raw in messages.get(NS + '/dragon_state', [])],
        'bag_contacts': [header_stamp(raw) for _, raw in messages.get(NS + '/contacts', [])],
    }
    checked = [stamp for _, stamp in contacts]
    result['checked'] = checked
    # A frame is published once its poses are (its state goes first, so a SIGINT between the
    # two leaves a state without poses: that frame was never published whole).
    result['published'] = published = set(poses) | set(result['bag_poses']) | set(checked)
    record_figure('load: run', '%.1f s at publish_rate_hz 2000: %d frames published '
                  '(%.0f Hz achieved)' % (run_s, len(published), len(published) / run_s))
    record_figure('load: handle_poses published vs recorded vs received here',
                  '%d / %d / %d' % (len(published), len(set(result['bag_poses'])),
                                    len(set(poses))))
    record_figure('load: dragon_state recorded, contacts recorded / received here',
                  '%d, %d / %d' % (len(result['bag_states']), len(result['bag_contacts']),
                                   len(contacts)))
    record_figure('load: frames checked by the collision node',
                  '%d of %d (%.1f %%)' % (len(set(checked)), len(published),
                                          100.0 * len(set(checked)) / len(published)))
    for name in rss_start:
        record_figure('load: RSS %s start / end (KiB)' % name,
                      '%s / %s' % (rss_start[name], rss_end[name]))
    return result


def test_recorder_records_every_published_frame(run):
    bag_poses, published = run['bag_poses'], run['published']
    assert bag_poses, 'no frames in the bag'
    assert len(bag_poses) == len(set(bag_poses)), 'a frame recorded twice'
    missing = sorted(published - set(bag_poses), key=_seconds)
    first, last = min(bag_poses, key=_seconds), max(bag_poses, key=_seconds)
    where = {'before the first recorded': sum(_seconds(s) < _seconds(first) for s in missing),
             'after the last recorded': sum(_seconds(s) > _seconds(last) for s in missing)}
    where['in between'] = len(missing) - sum(where.values())
    record_figure('load: published frames missing from the bag', '%d %s' % (len(missing), where))
    # Were the first frames never delivered to the recorder, or did it take them late?
    first_raw = min(run['messages'][NS + '/handle_poses'],
                    key=lambda m: _seconds(header_stamp(m[1])))
    record_figure('load: recorder first frame', 'stamped %.3f s after the first published, '
                  'received %.1f ms after its stamp'
                  % (_seconds(first) - min(_seconds(x) for x in published),
                     1e3 * (1e-9 * first_raw[0] - _seconds(first))))
    assert not missing, '%d published frames not in the bag: %s' % (len(missing), where)


def test_recorder_keeps_each_frame_whole(run):
    """Every recorded frame has both its poses and its state, and every contacts seen here."""
    states, poses = set(run['bag_states']), set(run['bag_poses'])
    assert poses <= states, '%d frames recorded without their state' % len(poses - states)
    # Only the frame interrupted by the kinematics node's SIGINT may lack its poses.
    extra = states - poses
    assert len(extra) <= 1 and all(_seconds(s) > _seconds(max(poses, key=_seconds))
                                   for s in extra), sorted(extra)[:5]
    assert set(run['checked']) <= set(run['bag_contacts'])


def test_collision_keeps_up_or_skips_only_stale_frames(run):
    checked, published = run['checked'], run['published']
    assert checked, 'no contacts at all'
    assert set(checked) <= published
    assert all(_seconds(a) < _seconds(b) for a, b in zip(checked, checked[1:])), \
        'contacts out of publishing order: a stale frame was checked after a newer one'
    assert run['caught_up'], 'no frame as new as %s was checked while frames came' % (
        run['reference'],)
    assert _seconds(max(checked, key=_seconds)) >= _seconds(run['reference'])


def test_collision_memory_stays_bounded(run):
    growth = run['rss_end']['collision_node'] - run['rss_start']['collision_node']
    assert growth < RSS_GROWTH_BOUND_KIB, 'collision node grew by %d KiB' % growth


def test_pose_to_contacts_latency_is_reported(run):
    latencies = np.array([arrival - _seconds(stamp) for arrival, stamp in run['contacts']])
    p50, p99 = np.percentile(latencies, [50, 99])
    record_figure('load: pose -> contacts latency p50 / p99 / max (ms)',
                  '%.2f / %.2f / %.2f' % (1e3 * p50, 1e3 * p99, 1e3 * latencies.max()))
    assert np.all(latencies > -1e-3), 'contacts before their frame: clocks disagree'
