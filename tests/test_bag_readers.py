"""
Bags every reader reads (issue #20): a real recorded bag, message by message, with each reader.

The graph runs as ``dragon_bringup --record`` with the planner's service events listed (as the
main job records them); this process calls every planner service. Each reader of
``bag_readers`` (the docs' rosbags snippet as printed, rosbags' MCAP and sqlite3 readers, mcap +
mcap-ros2-support, rclpy's deserialize_message) must decode exactly the messages the storage
file holds, counted here by hand from the file itself (MCAP records parsed byte by byte, or
SQL on the sqlite3 file), per topic.
"""

import json
import os
from pathlib import Path
import sqlite3
import struct

import bag_readers
from graph_helpers import Bringup, call_service, wait_for, wait_recorded
from liveness import liveness_s
import pytest

pytestmark = pytest.mark.graph

SERVICES = ('coil_in_limit', 'search_pitch', 'max_head_speed', 'plan_turnaround')
EVENTS = ['/dragon/planner/%s/_service_event' % s for s in SERVICES]
FRAME_TOPICS = ['/dragon/handle_poses', '/dragon/dragon_state', '/dragon/contacts',
                '/dragon/planner/plan']


def _string(data, offset):
    (length,) = struct.unpack_from('<I', data, offset)
    return data[offset + 4:offset + 4 + length].decode(), offset + 4 + length


def _mcap_records(data):
    """Yield (opcode, body) of every record of an MCAP file, chunks opened (no compression)."""
    assert data[:8] == b'\x89MCAP0\r\n'
    offset = 8
    while offset + 9 <= len(data):
        opcode, length = struct.unpack_from('<BQ', data, offset)
        body = data[offset + 9:offset + 9 + length]
        offset += 9 + length
        if opcode == 0x06:   # chunk: start, end, size, crc, compression, records
            compression, at = _string(body, 28)
            assert compression == '', compression
            yield from _mcap_records(b'\x89MCAP0\r\n' + body[at + 8:])
        else:
            yield opcode, body


def raw_counts(bag):
    """{topic: messages} the storage file holds, without any bag library."""
    bag = Path(bag)
    counts = {}
    for path in bag.glob('*.mcap'):
        topics = {}
        for opcode, body in _mcap_records(path.read_bytes()):
            if opcode == 0x04:   # channel: id, schema id, topic
                topics[struct.unpack_from('<H', body)[0]] = _string(body, 4)[0]
            elif opcode == 0x05:   # message: channel id
                topic = topics[struct.unpack_from('<H', body)[0]]
                counts[topic] = counts.get(topic, 0) + 1
    for path in bag.glob('*.db3'):
        with sqlite3.connect('file:%s?mode=ro' % path, uri=True) as db:
            counts.update(db.execute('SELECT topics.name, COUNT(*) FROM messages JOIN topics '
                                     'ON messages.topic_id = topics.id GROUP BY topics.name'))
    return counts


@pytest.fixture(scope='module', params=['mcap', 'sqlite3'])
def recorded(request, tmp_path_factory):
    """Record the whole graph, every planner service called once; return (storage, path)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from dragon_msgs import srv
    storage = request.param
    bag = tmp_path_factory.mktemp('readers') / 'bag'
    topics = ['handle_poses', 'dragon_state', 'contacts', 'planner/plan'] + [
        'planner/%s/_service_event' % s for s in SERVICES]
    graph = Bringup('--record', str(bag), '--storage', storage,
                    '-p', 'kinematics.publish_rate_hz:=20.0',
                    '-p', 'planner.service_introspection:=contents',
                    '-p', 'recorder.topics:=[%s]' % ', '.join(topics),
                    '-p', 'recorder.flush_period_s:=0.2', env=dict(os.environ))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    node = rclpy.create_node('reader_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        clients = {s: node.create_client(getattr(srv, ''.join(w.title() for w in s.split('_'))),
                                         '/dragon/planner/' + s) for s in SERVICES}
        requests = {s: clients[s].srv_type.Request() for s in SERVICES}
        # Calls until the recorder has written events of the first: its subscriptions matched.
        assert wait_for(lambda: call_service(node, executor, clients['coil_in_limit'],
                                             requests['coil_in_limit'], timeout=60.0)
                        is not None and wait_recorded(node, executor, EVENTS[0], 3.0),
                        liveness_s(3.0)), graph.output()[-3000:]
        for service in SERVICES:
            answer = call_service(node, executor, clients[service], requests[service],
                                  timeout=120.0)
            assert answer is not None and answer.success, (service, answer)
        assert wait_recorded(node, executor, EVENTS[-1], liveness_s(0.5))
        for topic in FRAME_TOPICS:   # what the readers are held to: frames in the bag
            assert wait_recorded(node, executor, topic, liveness_s(0.5)), (
                topic, graph.output()[-6000:])
        code, _ = graph.interrupt()
        assert code == 0, graph.output()[-3000:]
    finally:
        graph.close()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    return storage, bag


def _check(counts, bag):
    expected = raw_counts(bag)
    assert counts == expected
    for topic in FRAME_TOPICS:
        assert expected.get(topic, 0) > 0, (topic, expected)
    for topic in EVENTS:   # request received and response sent of a call, at least
        assert expected.get(topic, 0) >= 2, (topic, expected)


def test_the_docs_snippet_reads_every_message(recorded):
    _, bag = recorded
    _check(bag_readers.docs_snippet(bag), bag)


def test_rosbags_reads_every_message_from_the_bags_own_definitions(recorded):
    _, bag = recorded
    _check(bag_readers.rosbags_counts(bag), bag)


def test_mcap_ros2_support_reads_every_message(recorded):
    storage, bag = recorded
    if storage != 'mcap':
        pytest.skip('a sqlite3 bag has no MCAP file')
    _check(bag_readers.mcap_ros2_counts(bag), bag)


def test_rclpy_reads_every_message_with_the_installed_types(recorded):
    _, bag = recorded
    _check(bag_readers.rclpy_counts(bag), bag)


def test_the_main_jobs_reading_and_the_calls_still_work(recorded):
    from dragon_recorder.bag_reader import read_bag
    _, bag = recorded
    counts, errors, contacts, _, calls = read_bag(bag)
    assert not errors, errors
    assert {t: c[1] for t, c in counts.items()} == raw_counts(bag)
    # No frame lost (the first calls' events may precede the recorder's match: not counted).
    assert all(counts[t][2] == 0 for t in FRAME_TOPICS), counts
    assert contacts['frames'] == raw_counts(bag)['/dragon/contacts']
    assert {c['service'] for c in calls} == {'/dragon/planner/' + s for s in SERVICES}
    assert all(c['success'] for c in calls)


# --- what rosbags cannot read, for a reason outside the project (README, docs/bags.md) ----------

def test_rosbags_refuses_an_empty_float64_sequence_as_fast_cdr_writes_it(tmp_path):
    """
    Pin: rosbags 0.11 cannot decode a message whose empty float64[] is followed by more fields.

    Fast CDR (rclpy, the wire, the bag) pads to 8 after the length of an empty sequence of
    8-byte values; rosbags does not. A refused CoilInLimit answers an empty DragonState
    (``speeds`` empty, ``segments`` after it): its RESPONSE_SENT event is such a message. The
    other readers decode it; the project's bag_reader falls back to rclpy for it.
    """
    from dragon_recorder.bag_reader import read_bag
    from dragon_recorder.bag_writer import BagSink, make_typestore
    from dragon_recorder.service_events import bag_msgtype, register_srv, ROS_TYPES_KEY
    from dragon_msgs.srv import CoilInLimit
    from rclpy.serialization import serialize_message
    from rosbags.serde import SerdeError
    from ament_index_python.packages import get_package_share_directory
    share = get_package_share_directory('dragon_msgs')
    typestore = make_typestore([('dragon_msgs', os.path.join(share, 'msg'))])
    event_type = register_srv(typestore, 'dragon_msgs', os.path.join(share, 'srv'),
                              'CoilInLimit')
    event = CoilInLimit.Event()
    event.info.event_type = 2   # RESPONSE_SENT
    event.response = [CoilInLimit.Response(success=False, message='pitch must be > 0')]
    topic = EVENTS[0]
    sink = BagSink(tmp_path / 'bag', typestore)
    sink.set_custom(ROS_TYPES_KEY, json.dumps({topic: event_type}))   # as the recorder does
    sink.write(topic, bag_msgtype(event_type), 1, serialize_message(event))
    sink.close()
    bag = tmp_path / 'bag'
    assert bag_readers.mcap_ros2_counts(bag) == {topic: 1}
    assert bag_readers.rclpy_counts(bag) == {topic: 1}
    with pytest.raises(SerdeError, match='size mismatch'):
        bag_readers.rosbags_counts(bag)
    with pytest.raises(SerdeError, match='size mismatch'):
        bag_readers.docs_snippet(bag)
    counts, errors, *_ = read_bag(bag)
    assert counts[topic][1] == 1 and not errors, errors
