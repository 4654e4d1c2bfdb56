"""
The recorder: what the test publishes is what the bag holds, read back by an independent reader.

The recorder runs as its installed executable under /dragon; this process publishes every graph
topic type with its own rclpy context (the plan before the recorder starts: TRANSIENT_LOCAL must
still bring it in), SIGINTs the recorder once the DDS writers report every message acknowledged,
and reads the bag with ``rosbags.rosbag2.Reader`` and a typestore built from the bag's own
message definitions only. A SIGKILLed recorder's MCAP file is parsed record by record here.
"""

import json
import os
import signal
import struct
import time

from graph_helpers import wait_for, watch_diagnostic
from liveness import liveness_s
import pytest
import yaml

pytestmark = pytest.mark.graph

N_MESSAGES = 25


# --- pure parts: topic entries, QoS conversion, bag paths --------------------------------------

def test_topic_entries():
    from dragon_recorder.recorder_topics import parse_topic, parse_topics
    spec = parse_topic('planner/plan')
    assert (spec.msgtype, spec.transient_local) == ('dragon_msgs/msg/TurnaroundPlan', True)
    assert parse_topic('/x/handle_poses').msgtype == 'geometry_msgs/msg/PoseArray'
    spec = parse_topic('chatter:std_msgs/msg/String:transient_local')
    assert (spec.name, spec.msgtype, spec.transient_local) == ('chatter', 'std_msgs/msg/String',
                                                               True)
    assert spec.python_type == ('std_msgs.msg', 'String')
    assert not parse_topic('chatter:std_msgs/msg/String').transient_local
    # Decode checks: all but the kinematics node's own frame streams (docs/bags.md).
    assert [parse_topic(n).checked for n in ('handle_poses', 'dragon_state', 'contacts', 'path',
                                             'planner/plan', 'planner/coil_in_limit/'
                                             '_service_event', 'chatter:std_msgs/msg/String')] \
        == [False, False, True, True, True, True, True]
    for bad in ('chatter', 'bad name', 'a:std_msgs/String', 'a:std_msgs/msg/String:latched',
                'a:b/msg/C:volatile:x', '', 3):
        with pytest.raises(ValueError):
            parse_topic(bad)
    with pytest.raises(ValueError, match='twice'):
        parse_topics(['contacts', 'contacts'])
    with pytest.raises(ValueError, match='empty'):
        parse_topics([])


def test_qos_conversion_matches_rosbag2_metadata():
    from dragon_recorder.bag_qos import duration_time, make_qos
    from rosbags.rosbag2.metadata import dump_qos_v9
    assert duration_time(2**63 - 1) == (9223372036, 854775807)
    assert duration_time(1_500_000_000) == (1, 500_000_000)
    with pytest.raises(ValueError):
        duration_time(-1)
    dumped = dump_qos_v9([make_qos(1, 10, 1, 1)])[0]
    assert dumped['history'] == 'keep_last' and dumped['depth'] == 10
    assert dumped['reliability'] == 'reliable' and dumped['durability'] == 'transient_local'
    assert dumped['deadline'] == {'sec': 9223372036, 'nsec': 854775807}
    with pytest.raises(ValueError):
        make_qos(1, -1, 1, 1)


def test_bag_path_safety(tmp_path):
    from dragon_recorder.bag_paths import BagExistsError, prepare_bag_path
    from dragon_recorder.bag_writer import BagSink, make_typestore
    typestore = make_typestore()
    bag = tmp_path / 'bag'
    sink = BagSink(bag, typestore, 'mcap')
    sink.write('/a', 'std_msgs/msg/Empty', 1, b'\x00\x01\x00\x00\x00')
    assert sink.close()[0].count == 1
    with pytest.raises(BagExistsError, match='exists already'):
        prepare_bag_path(bag, overwrite=False)
    assert prepare_bag_path(bag, overwrite=True) == bag and not bag.exists()
    other = tmp_path / 'not_a_bag'
    other.mkdir()
    (other / 'notes.txt').write_text('keep me')
    with pytest.raises(BagExistsError, match='not deleting'):
        prepare_bag_path(other, overwrite=True)
    assert (other / 'notes.txt').read_text() == 'keep me'
    with pytest.raises(ValueError):
        BagSink(tmp_path / 'x', typestore, 'rosbag1')
    sink = BagSink(tmp_path / 'y', typestore, 'sqlite3')
    with pytest.raises(ValueError, match='unknown to the typestore'):
        sink.write('/b', 'dragon_msgs/msg/Nope', 1, b'')
    sink.close()


# --- the recorder as a process ------------------------------------------------------------------

def _publishers(node):
    from dragon_msgs.msg import ContactArray, DragonState, TurnaroundPlan
    from geometry_msgs.msg import PoseArray
    from rclpy.qos import DurabilityPolicy, QoSProfile
    # Deep histories: a burst of N messages must not overwrite samples not yet acknowledged.
    # Durabilities as the graph's own publishers offer them (README, QoS).
    frames = QoSProfile(depth=N_MESSAGES + 5, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return {
        '/dragon/handle_poses': node.create_publisher(PoseArray, '/dragon/handle_poses',
                                                      frames),
        '/dragon/dragon_state': node.create_publisher(DragonState, '/dragon/dragon_state',
                                                      frames),
        '/dragon/contacts': node.create_publisher(ContactArray, '/dragon/contacts', frames),
        '/dragon/planner/plan': node.create_publisher(TurnaroundPlan, '/dragon/planner/plan',
                                                      latched),
    }


def _message(topic, i):
    """Message i of ``topic``; each field is recognisable after the round trip."""
    from dragon_msgs.msg import BenchContact, ContactArray, DragonState, TurnaroundPlan
    from geometry_msgs.msg import Pose, PoseArray
    if topic.endswith('plan'):
        msg = TurnaroundPlan(pitch=1.7, turnaround_radius=4.5, collision_free=True)
    elif topic.endswith('handle_poses'):
        msg = PoseArray(poses=[Pose() for _ in range(i % 4)])
        for k, pose in enumerate(msg.poses):
            pose.position.x = i + 0.25 * k
    elif topic.endswith('dragon_state'):
        msg = DragonState(scenario_time=0.5 * i, speeds=[float(i)] * 3, segments=[1, 2, 3])
    else:
        msg = ContactArray(min_clearance=-0.001 * i,
                           contacts=[BenchContact(bench_a=i, bench_b=i + 2, depth=0.01)])
    msg.header.stamp.sec = i
    msg.header.frame_id = 'dragon'
    return msg


def _check(topic, i, msg):
    """Assert that the deserialized bag message ``msg`` is message i of ``topic``."""
    assert msg.header.stamp.sec == i and msg.header.frame_id == 'dragon'
    if topic.endswith('plan'):
        assert (msg.pitch, msg.turnaround_radius, msg.collision_free) == (1.7, 4.5, True)
    elif topic.endswith('handle_poses'):
        assert [p.position.x for p in msg.poses] == [i + 0.25 * k for k in range(i % 4)]
    elif topic.endswith('dragon_state'):
        assert msg.scenario_time == 0.5 * i and list(msg.speeds) == [float(i)] * 3
        assert list(msg.segments) == [1, 2, 3]
    else:
        assert msg.min_clearance == -0.001 * i
        assert [(c.bench_a, c.bench_b) for c in msg.contacts] == [(i, i + 2)]


def _read_bag(path):
    """(metadata, {topic: [(timestamp, message)]}) with a typestore built from the bag alone."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    typestore = get_typestore(Stores.EMPTY)
    messages = {}
    with Reader(path) as reader:
        for connection in reader.connections:
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        for connection, stamp, raw in reader.messages():
            msg = typestore.deserialize_cdr(raw, connection.msgtype)
            messages.setdefault(connection.topic, []).append((stamp, msg))
        connections = list(reader.connections)
    with open(path / 'metadata.yaml') as stream:
        metadata = yaml.safe_load(stream)['rosbag2_bagfile_information']
    return metadata, connections, messages


def _wait_matched(publishers, executor, timeout=None):
    return wait_for(lambda: all(p.get_subscription_count() > 0 for p in publishers.values()),
                    liveness_s(0.3) if timeout is None else timeout, executor)


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_every_published_message_is_in_the_bag(storage, tmp_path, ros_node, processes):
    from rclpy.duration import Duration
    node, executor = ros_node
    publishers = _publishers(node)
    publishers['/dragon/planner/plan'].publish(_message('plan', 0))
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', 'storage:=%s' % storage)
    assert _wait_matched(publishers, executor), recorder.output()
    before = time.time_ns()
    for i in range(N_MESSAGES):
        for topic, publisher in publishers.items():
            if not topic.endswith('plan'):
                publisher.publish(_message(topic, i))
    for publisher in publishers.values():
        assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    after = time.time_ns()
    code, seconds, output = recorder.interrupt(timeout=liveness_s(0.1))
    assert code == 0, output
    assert seconds < liveness_s(0.1)
    metadata, connections, messages = _read_bag(bag)
    assert metadata['storage_identifier'] == storage
    assert set(messages) == set(publishers), output
    assert len(messages['/dragon/planner/plan']) == 1
    _check('plan', 0, messages['/dragon/planner/plan'][0][1])
    for topic in publishers:
        if topic.endswith('plan'):
            continue
        assert len(messages[topic]) == N_MESSAGES, topic
        for i, (stamp, msg) in enumerate(messages[topic]):
            _check(topic, i, msg)
            assert before <= stamp <= after  # receive time, not the header stamp (i s)
    assert metadata['message_count'] == 3 * N_MESSAGES + 1
    qos = {c.topic: c.ext.offered_qos_profiles for c in connections}
    assert [q.durability.name for q in qos['/dragon/planner/plan']] == ['TRANSIENT_LOCAL']
    assert [q.reliability.name for q in qos['/dragon/contacts']] == ['RELIABLE']
    assert 'closed bag' in output and ('/dragon/handle_poses (geometry_msgs/msg/PoseArray): %d'
                                       % N_MESSAGES) in output


def test_frames_published_before_the_recorder_matched_are_recorded(tmp_path, ros_node,
                                                                   processes):
    """Poses and states are transient local: a late reader gets the writer's history."""
    from rclpy.duration import Duration
    node, executor = ros_node
    publishers = _publishers(node)
    del publishers['/dragon/contacts'], publishers['/dragon/planner/plan']
    for i in range(N_MESSAGES):
        for topic, publisher in publishers.items():
            publisher.publish(_message(topic, i))
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag)
    assert _wait_matched(publishers, executor), recorder.output()
    for publisher in publishers.values():
        assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    code, _, output = recorder.interrupt(timeout=liveness_s(0.1))
    assert code == 0, output
    _, _, messages = _read_bag(bag)
    for topic in publishers:
        assert [msg.header.stamp.sec for _, msg in messages[topic]] == list(range(N_MESSAGES))


def test_a_volatile_publisher_is_reported_and_recorded_when_asked(tmp_path, ros_node,
                                                                  processes):
    from geometry_msgs.msg import PoseArray
    from rclpy.duration import Duration
    node, executor = ros_node
    publisher = node.create_publisher(PoseArray, '/dragon/handle_poses', N_MESSAGES + 5)
    default = processes('dragon_recorder', 'recorder_node', '-p',
                        'bag_path:=%s' % (tmp_path / 'a'))
    hint = "give the topic as 'handle_poses:geometry_msgs/msg/PoseArray:volatile'"
    assert wait_for(lambda: hint in default.output(), liveness_s(0.3), executor), default.output()
    assert 'NOT recorded' in default.output()
    assert default.interrupt(timeout=liveness_s(0.1))[0] == 0
    bag = tmp_path / 'b'
    asked = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag, '-p',
                      "topics:=['handle_poses:geometry_msgs/msg/PoseArray:volatile']")
    assert _wait_matched({'poses': publisher}, executor), asked.output()
    for i in range(N_MESSAGES):
        publisher.publish(_message('handle_poses', i))
    assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    code, _, output = asked.interrupt(timeout=liveness_s(0.1))
    assert code == 0, output
    _, _, messages = _read_bag(bag)
    assert len(messages['/dragon/handle_poses']) == N_MESSAGES


def _garbage_paths(good):
    """Bytes on /dragon/path that are no Path: cut short, random, with bytes left over."""
    import random
    rng = random.Random(11)
    return [good[:len(good) // 2], b'\x00\x01\x00\x00' + bytes(range(40)),
            good[:4] + bytes(rng.randrange(256) for _ in range(300)), good + bytes(8)]


def test_messages_that_do_not_decode_are_kept_off_their_channel_and_counted(tmp_path, ros_node,
                                                                            processes):
    """
    F11: a bag holds on each typed channel only messages its readers decode.

    Before, garbage published on /dragon/path went into the Path channel verbatim, and rosbags
    and rclpy failed on it. A refused coil_in_limit call's RESPONSE_SENT event (well-formed,
    which rosbags 0.11 alone misreads, docs/bags.md) stays in its channel.
    """
    from dragon_msgs.srv import CoilInLimit
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from rclpy.serialization import deserialize_message, serialize_message
    node, executor = ros_node
    paths = []
    for k in range(3):
        path = Path()
        path.header.frame_id = 'dragon'
        path.poses = [PoseStamped() for _ in range(k + 2)]
        for j, pose in enumerate(path.poses):
            pose.pose.position.x = 10.0 * k + j
        paths.append(serialize_message(path))
    garbage = _garbage_paths(paths[0])
    events = [CoilInLimit.Event(), CoilInLimit.Event()]
    events[0].info.event_type, events[0].request = 1, [CoilInLimit.Request(pitch=5e-324)]
    events[1].info.event_type, events[1].response = 2, [CoilInLimit.Response(
        success=False, message='pitch must be 0 (= 0.55 m) or in [0.05, 10] m, got 5e-324')]
    event_topic = '/dragon/planner/coil_in_limit/_service_event'
    publishers = {
        '/dragon/path': node.create_publisher(Path, '/dragon/path', QoSProfile(
            depth=20, durability=DurabilityPolicy.TRANSIENT_LOCAL)),
        event_topic: node.create_publisher(CoilInLimit.Event, event_topic, 20)}
    undecodable, subscription = watch_diagnostic(node, 'recorder: gaps',
                                                 'undecodable./dragon/path')
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag, '-p',
                         "topics:=['path', 'planner/coil_in_limit/_service_event']")
    assert _wait_matched(publishers, executor), recorder.output()
    for good, bad in zip(paths + [None], garbage):
        if good is not None:
            publishers['/dragon/path'].publish(good)
        publishers['/dragon/path'].publish(bad)
    for event in events:
        publishers[event_topic].publish(event)
    publishers[event_topic].publish(b'\x00\x01\x00\x00garbage')
    for publisher in publishers.values():
        assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    assert wait_for(lambda: undecodable and undecodable[-1] == len(garbage), liveness_s(0.3),
                    executor), (undecodable, recorder.output())
    node.destroy_subscription(subscription)
    code, _, output = recorder.interrupt(timeout=liveness_s(0.1))
    assert code == 0, output
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    typestore = get_typestore(Stores.EMPTY)
    raw = {}
    with Reader(bag) as reader:
        for connection in reader.connections:
            if not connection.topic.startswith(event_topic):
                typestore.register(get_types_from_msg(connection.msgdef.data,
                                                      connection.msgtype))
        for connection, _, data in reader.messages():
            raw.setdefault(connection.topic, []).append(bytes(data))
    # The typed channel: the good paths, in order, each read by rosbags from the bag alone.
    read = [typestore.deserialize_cdr(d, 'nav_msgs/msg/Path') for d in raw['/dragon/path']]
    assert [[p.pose.position.x for p in m.poses] for m in read] == [
        [10.0 * k + j for j in range(k + 2)] for k in range(3)]
    # The garbage as received on the raw channel (a UInt8MultiArray every reader reads): the
    # bytes published, which DDS pads to a multiple of 4.
    kept = [typestore.deserialize_cdr(d, 'std_msgs/msg/UInt8MultiArray')
            for d in raw['/dragon/path/_undecodable']]
    assert [m.data.tobytes() for m in kept] == [g + bytes(-len(g) % 4) for g in garbage]
    # Service events: both well-formed ones typed (rclpy reads them), the garbage raw.
    calls = [deserialize_message(d, CoilInLimit.Event) for d in raw[event_topic]]
    assert [c.info.event_type for c in calls] == [1, 2]
    assert calls[1].response[0].message.startswith('pitch must be 0')
    assert len(raw[event_topic + '/_undecodable']) == 1
    with open(bag / 'metadata.yaml') as stream:
        custom = yaml.safe_load(stream)['rosbag2_bagfile_information']['custom_data']
    report = json.loads(custom['dragon_recorder_gaps'])
    assert report['/dragon/path']['undecodable'] == len(garbage), report
    assert report[event_topic]['undecodable'] == 1, report
    assert 'does not decode as its type' in output, output


def test_refuses_to_overwrite_and_replaces_on_request(tmp_path, processes):
    from rosbags.rosbag2 import Reader
    bag = tmp_path / 'bag'
    first = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag)
    assert wait_for(lambda: (bag / 'metadata.yaml').exists() or (bag / 'bag.mcap').exists(),
                    liveness_s(0.3))
    assert first.interrupt()[0] == 0
    stamp = (bag / 'metadata.yaml').stat().st_mtime_ns
    refused = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag)
    assert refused.popen.wait(liveness_s(0.3)) == 2
    assert 'exists already' in refused.output()
    assert (bag / 'metadata.yaml').stat().st_mtime_ns == stamp
    replaced = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', 'overwrite:=true', '-p', 'storage:=sqlite3')
    assert wait_for(lambda: (bag / 'bag.db3').exists(), liveness_s(0.3)), replaced.output()
    assert replaced.interrupt()[0] == 0
    with Reader(bag) as reader:
        assert reader.message_count == 0
    assert _read_bag(bag)[0]['storage_identifier'] == 'sqlite3'


def test_bad_parameters_exit_with_code_2(tmp_path, processes):
    for args in (['-p', 'storage:=rosbag1'], ['-p', 'topics:=[nothing_known]'],
                 ['-p', 'overwrite:=maybe'], ['-p', 'topics:=[a:b]']):
        proc = processes('dragon_recorder', 'recorder_node',
                         '-p', 'bag_path:=%s' % (tmp_path / 'b'), *args)
        assert proc.popen.wait(liveness_s(0.3)) == 2, proc.output()
        assert 'recorder:' in proc.output()
    assert not (tmp_path / 'b').exists()


def _mcap_messages(path):
    """Count Message records of an MCAP file without summary (uncompressed chunks), by hand."""
    data = path.read_bytes() if path.exists() else b''
    if len(data) < 8:
        return 0  # the header is still in the writer's buffer
    assert data[:8] == b'\x89MCAP0\r\n'
    count, offset = 0, 8
    while offset + 9 <= len(data):
        opcode, length = struct.unpack_from('<BQ', data, offset)
        body = data[offset + 9:offset + 9 + length]
        if len(body) < length:
            break  # a record cut by the kill
        if opcode == 0x06:  # chunk: start, end, size, crc, compression, records
            (compression_length,) = struct.unpack_from('<I', body, 28)
            assert body[32:32 + compression_length] == b''
            records = body[32 + compression_length + 8:]
            inner = 0
            while inner + 9 <= len(records):
                sub_op, sub_length = struct.unpack_from('<BQ', records, inner)
                count += sub_op == 0x05
                inner += 9 + sub_length
        count += opcode == 0x05
        offset += 9 + length
    return count


def _db3_messages(path):
    """Count the committed rows of a rosbag2 sqlite3 file, opened read-only."""
    import sqlite3
    if not path.exists():
        return 0
    connection = sqlite3.connect('file:%s?mode=ro' % path, uri=True)
    try:
        return connection.execute('SELECT COUNT(*) FROM messages').fetchone()[0]
    except sqlite3.OperationalError:  # the schema is not committed yet
        return 0
    finally:
        connection.close()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_sigkill_loses_at_most_one_flush_period(storage, tmp_path, ros_node, processes):
    from rclpy.duration import Duration
    node, executor = ros_node
    publishers = _publishers(node)
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', 'flush_period_s:=0.2', '-p', 'storage:=' + storage)
    assert _wait_matched(publishers, executor), recorder.output()
    topic = '/dragon/contacts'
    for i in range(N_MESSAGES):
        publishers[topic].publish(_message(topic, i))
    assert publishers[topic].wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    count = ((lambda: _mcap_messages(bag / 'bag.mcap')) if storage == 'mcap'
             else (lambda: _db3_messages(bag / 'bag.db3')))
    assert wait_for(lambda: count() == N_MESSAGES, liveness_s(0.1))
    os.kill(recorder.pid, signal.SIGKILL)
    recorder.popen.wait(liveness_s(0.1))
    assert count() == N_MESSAGES
    # The last flush left a provisional metadata.yaml: once repaired the bag reads back whole.
    from dragon_recorder.bag_paths import is_unfinished_bag, repair_bag
    assert is_unfinished_bag(bag)
    repair_bag(bag)
    _, _, messages = _read_bag(bag)
    assert len(messages[topic]) == N_MESSAGES


def test_a_burst_received_before_sigint_is_drained_into_the_bag(tmp_path, ros_node, processes):
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import UInt32
    node, executor = ros_node
    burst = 3000
    publisher = node.create_publisher(UInt32, '/dragon/counter', QoSProfile(depth=burst))
    bag = tmp_path / 'bag'
    # The drain's default 2 s fits the start script's stop grace, not a machine of any speed:
    # here it gets a liveness bound, so the test checks that nothing received is lost.
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', "topics:=['counter:std_msgs/msg/UInt32']",
                         '-p', 'drain_limit_s:=%.3f' % liveness_s(0.3))
    assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3)), \
        recorder.output()
    for i in range(burst):
        publisher.publish(UInt32(data=i))
    assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.3)))
    code, _, output = recorder.interrupt(timeout=2.0 * liveness_s(0.3))
    assert code == 0, output
    _, _, messages = _read_bag(bag)
    assert [m.data for _, m in messages['/dragon/counter']] == list(range(burst))


class _Stream:
    """
    An executor whose spins (>= 2 ms each) deliver one message to ``node`` every ``every`` spins.

    ``spun`` counts the spins; ``hurry`` is raised at spin ``hurry_at``.
    """

    def __init__(self, node, every=1, hurry=None, hurry_at=None):
        import types
        self.context = types.SimpleNamespace(ok=lambda: True)
        self.node, self.every, self.hurry, self.hurry_at = node, every, hurry, hurry_at
        self.spun = 0

    def spin_once(self, timeout_sec):
        time.sleep(min(timeout_sec, 0.002))
        self.spun += 1
        if self.spun % self.every == 0:
            self.node.messages_received += 1
        if self.spun == self.hurry_at:
            self.hurry.raise_flag()


def test_the_drain_ends_when_hurried_or_at_a_pause_after_its_limit():
    """A stream that never pauses ends only by the second signal; one that pauses, at the limit."""
    import types
    from dragon_recorder.drain import drain
    from dragon_ros.signal_flags import SignalFlag
    hurry = SignalFlag()
    node = types.SimpleNamespace(messages_received=7)
    stream = _Stream(node, hurry=hurry, hurry_at=5)
    assert drain(node, stream, hurry, limit_s=0.0) == 5 and stream.spun == 5
    # Every other spin empty: never idle (two empty spins in a row), so limit_s ends it; each
    # spin sleeps >= 2 ms, so within 0.2 s there are at most 101 of them, on any machine.
    node = types.SimpleNamespace(messages_received=0)
    stream = _Stream(node, every=2)
    started = time.monotonic()
    taken = drain(node, stream, SignalFlag(), limit_s=0.2)
    assert time.monotonic() - started >= 0.2 and stream.spun <= 102
    assert taken == stream.spun // 2 > 0


def test_a_second_signal_raises_hurry():
    """The runner's stop flags: the first SIGINT / SIGTERM stops, any later one hurries."""
    from dragon_ros.signal_flags import SIGNALS, StopFlags
    previous = {sig: signal.getsignal(sig) for sig in SIGNALS}
    try:
        flags = StopFlags().install()
        os.kill(os.getpid(), signal.SIGTERM)
        assert wait_for(flags.stop.is_set, liveness_s(0.05)) and not flags.hurry.is_set()
        os.kill(os.getpid(), signal.SIGINT)
        assert wait_for(flags.hurry.is_set, liveness_s(0.05))
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def test_default_bag_name_is_the_utc_time():
    import datetime
    from dragon_recorder.recorder_settings import default_bag_path
    moment = datetime.datetime(2024, 9, 6, 8, 30, 5, tzinfo=datetime.timezone.utc)
    assert default_bag_path(moment) == 'dragon_bag_20240906_083005'
