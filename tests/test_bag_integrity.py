"""
The bag never silently loses data (issue #25, D6-D8), checked from outside as a stranger would.

The installed nodes run as processes; every expected count comes from outside the recorder: the
collision node's own count of the frames it checked (each checked frame is one ``contacts``
message; its /diagnostics), the messages this process published, or what an observer of this
process received. The bag is read with the readers of ``bag_readers`` (rosbags, mcap, rclpy),
never with the recorder's own code.
"""

import json
import os
import signal

import bag_readers
from graph_helpers import Bringup, call_service, wait_for, wait_for_node, watch_diagnostic
from liveness import liveness_s
import pytest
import yaml

pytestmark = pytest.mark.graph

CONTACTS = '/dragon/contacts'
RATE_HZ = 50.0


def _metadata(bag):
    """Return metadata.yaml of a bag as a dict ({} while it does not exist or is replaced)."""
    try:
        with open(os.path.join(bag, 'metadata.yaml')) as stream:
            return yaml.safe_load(stream)['rosbag2_bagfile_information'] or {}
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}


def _gaps(bag):
    """Return the recorder's gap report kept in the bag's metadata: {topic: {lost, ...}}."""
    custom = _metadata(bag).get('custom_data') or {}
    return json.loads(custom.get('dragon_recorder_gaps', '{}'))


def _stamps(bag, topic):
    """Header stamps (sec, nanosec) of ``topic`` in a bag, in file order (rclpy decoding)."""
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    stamps = []
    with Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            if connection.topic == topic:
                msg = deserialize_message(bytes(raw), bag_readers.installed_type(
                    connection.msgtype))
                stamps.append((msg.header.stamp.sec, msg.header.stamp.nanosec))
    return stamps


def _stable(values, at_least=1):
    """Whether the last three reports of a counter agree (nothing new for ~2 s)."""
    return len(values) >= 3 and values[-1] == values[-2] == values[-3] >= at_least


# --- D6: contacts ------------------------------------------------------------------------------

def test_every_checked_frame_reaches_the_bag_though_the_recorder_starts_late_and_stalls(
        tmp_path, ros_node, processes):
    """
    A recorder that matches the collision node late (start-up, restart) or stalls gets them all.

    The collision node checks frames for ~2 s before the recorder exists, then the recorder is
    stopped (SIGSTOP) for 2 s, 100 frames at 50 Hz; after playback stops, the contacts in the
    bag must be every frame the collision node says it checked.
    """
    node, executor = ros_node
    checked, checked_sub = watch_diagnostic(node, 'collision: frame checks', 'frames_checked')
    processes('dragon_collision', 'collision_node')
    kinematics = processes('dragon_kinematics', 'kinematics_node', '-p',
                           'publish_rate_hz:=%g' % RATE_HZ, '-p', 'discovery_hold_s:=1.0')
    assert wait_for(lambda: checked and checked[-1] >= 2 * RATE_HZ, liveness_s(1.0), executor), \
        kinematics.output()
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', 'flush_period_s:=0.2')
    written, written_sub = watch_diagnostic(node, 'recorder: bag', 'messages.' + CONTACTS)
    assert wait_for(lambda: written and written[-1] > 0, liveness_s(1.0), executor), \
        recorder.output()
    os.kill(recorder.pid, signal.SIGSTOP)
    try:
        wait_for(lambda: False, 2.0, executor)
    finally:
        os.kill(recorder.pid, signal.SIGCONT)
    wait_for(lambda: False, 1.0, executor)
    assert kinematics.interrupt()[0] == 0
    assert wait_for(lambda: _stable(checked), liveness_s(0.5), executor)
    published = checked[-1]
    # Liveness only: the recorder catches up, or the comparison below says what is missing.
    wait_for(lambda: written and written[-1] >= published, liveness_s(0.5), executor)
    code, _, output = recorder.interrupt(timeout=liveness_s(0.2))
    assert code == 0, output
    node.destroy_subscription(checked_sub)
    node.destroy_subscription(written_sub)
    stamps = _stamps(bag, CONTACTS)
    print('contacts published %d, in the bag %d (lost %d)'
          % (published, len(stamps), published - len(stamps)))
    assert len(set(stamps)) == len(stamps) == published, output[-3000:]
    report = _gaps(bag)[CONTACTS]
    assert (report['lost'], report['before_first']) == (0, 0), report


def test_messages_the_recorder_never_got_are_reported(tmp_path, ros_node, processes):
    """
    Lost messages are reported: /diagnostics, the bag's metadata, what bag_reader returns.

    A publisher of this process keeps only 5 messages; while the recorder is stopped it
    publishes 300 of 20 kB, more than the transport holds for a stopped reader, so most never
    reach it. The report must say exactly how many of those it published are not in the bag.
    """
    from dragon_recorder.bag_reader import read_bag
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import String
    node, executor = ros_node
    topic = '/dragon/blob'
    publisher = node.create_publisher(String, topic, QoSProfile(depth=5))
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', "topics:=['blob:std_msgs/msg/String']",
                         '-p', 'flush_period_s:=0.2')
    assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3),
                    executor), recorder.output()
    lost_values, lost_sub = watch_diagnostic(node, 'recorder: gaps', 'lost.' + topic)
    # The recorder's reader can match a moment after this writer has matched it: what was
    # published before it matched is reported apart ('before_first'), also not silent.
    early_values, early_sub = watch_diagnostic(node, 'recorder: gaps', 'before_first.' + topic)
    blob = String(data='x' * 20000)
    sent = 0
    for _ in range(10):
        publisher.publish(blob)
        sent += 1
    assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    os.kill(recorder.pid, signal.SIGSTOP)
    try:
        for _ in range(300):
            publisher.publish(blob)
            sent += 1
    finally:
        os.kill(recorder.pid, signal.SIGCONT)
    for _ in range(10):
        publisher.publish(blob)
        sent += 1
    assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    in_bag = lambda: int(_metadata(bag).get('message_count', 0))  # noqa: E731
    assert wait_for(lambda: lost_values and early_values
                    and in_bag() + lost_values[-1] + early_values[-1] == sent,
                    liveness_s(0.5), executor), (sent, in_bag(), lost_values, early_values)
    node.destroy_subscription(lost_sub)
    node.destroy_subscription(early_sub)
    code, _, output = recorder.interrupt()
    assert code == 0, output
    recorded = sum(bag_readers.rosbags_counts(bag).values())
    early = early_values[-1]
    print('published %d, recorded %d, reported lost %d (and %d before its first)'
          % (sent, recorded, lost_values[-1], early))
    assert recorded < sent - 100   # the test did lose messages
    gaps = _gaps(bag)[topic]
    assert gaps['lost'] + gaps['before_first'] == sent - recorded == lost_values[-1] + early
    counts, errors, *_ = read_bag(bag)
    assert counts[topic][2] == gaps['lost'] + gaps['before_first'], counts
    assert not errors, errors


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_recorder_killed_under_bringup_loses_no_contact(storage, tmp_path, ros_node):
    """Kill -9 the recorder under ``dragon_bringup --record``: the restarted one catches up."""
    from dragon_msgs.msg import ContactArray
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile
    node, executor = ros_node
    seen = []
    node.create_subscription(
        ContactArray, CONTACTS, lambda m: seen.append((m.header.stamp.sec,
                                                       m.header.stamp.nanosec)),
        QoSProfile(history=HistoryPolicy.KEEP_ALL, durability=DurabilityPolicy.VOLATILE))
    bag = tmp_path / 'bag'
    graph = Bringup('--record', str(bag), '--storage', storage, '--no-planner', '-p',
                    'kinematics.publish_rate_hz:=%g' % RATE_HZ, env=dict(os.environ))
    try:
        assert wait_for(lambda: len(graph.pids('recorder')) == 1 and len(seen) > RATE_HZ,
                        liveness_s(1.0), executor), graph.output()[-3000:]
        os.kill(graph.pids('recorder')[0], signal.SIGKILL)
        assert wait_for(lambda: len(graph.pids('recorder')) == 2, liveness_s(0.5), executor)
        assert wait_for(lambda: int(_metadata(tmp_path / 'bag_1').get('message_count', 0)),
                        liveness_s(1.0), executor), graph.output()[-3000:]
        wait_for(lambda: False, 1.0, executor)
        code, _ = graph.interrupt()
        assert code == 0, graph.output()[-3000:]
    finally:
        graph.close()
    wait_for(lambda: False, 0.5, executor)   # the observer takes what is still on its way
    recorded = set(_stamps(bag, CONTACTS)) | set(_stamps(tmp_path / 'bag_1', CONTACTS))
    missing = sorted(set(seen) - recorded)
    print('%s: observer %d contacts, bags %d, missing %d'
          % (storage, len(seen), len(recorded), len(missing)))
    assert not missing, missing[:5]


# --- D7: a SIGKILLed standalone recorder -------------------------------------------------------

@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_sigkilled_recorder_leaves_a_bag_every_reader_opens(storage, tmp_path, ros_node,
                                                              processes):
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import UInt32
    node, executor = ros_node
    publisher = node.create_publisher(UInt32, '/dragon/counter', QoSProfile(depth=200))
    bag = tmp_path / 'bag'
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', "topics:=['counter:std_msgs/msg/UInt32']", '-p',
                         'storage:=' + storage, '-p', 'flush_period_s:=0.2')
    assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3),
                    executor), recorder.output()
    for i in range(150):
        publisher.publish(UInt32(data=i))
    assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    assert wait_for(lambda: _metadata(bag).get('message_count') == 150, liveness_s(0.3)), \
        _metadata(bag)
    os.kill(recorder.pid, signal.SIGKILL)
    recorder.popen.wait(liveness_s(0.1))
    readers = [bag_readers.rosbags_counts, bag_readers.rclpy_counts, bag_readers.docs_snippet]
    if storage == 'mcap':
        readers.append(bag_readers.mcap_ros2_counts)
    for reader in readers:   # as the kill left it: no repair, no recorder started again
        assert reader(bag) == {'/dragon/counter': 150}, reader.__name__


# --- D8: parameters at run time ----------------------------------------------------------------

def _set(node, executor, name, value):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    client = node.create_client(SetParameters, '/dragon/recorder/set_parameters')
    answer = call_service(node, executor, client, SetParameters.Request(
        parameters=[Parameter(name, value=value).to_parameter_msg()]))
    node.destroy_client(client)
    assert answer is not None, 'set_parameters unanswered'
    return answer.results[0]


def _get(node, executor, name):
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python
    client = node.create_client(GetParameters, '/dragon/recorder/get_parameters')
    answer = call_service(node, executor, client, GetParameters.Request(names=[name]))
    node.destroy_client(client)
    return parameter_value_to_python(answer.values[0])


def test_parameters_set_at_run_time_are_applied_or_refused(tmp_path, ros_node, processes):
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import UInt32
    node, executor = ros_node
    bag = tmp_path / 'bag'
    topics = ['counter:std_msgs/msg/UInt32']
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag,
                         '-p', 'topics:=%s' % json.dumps(topics), '-p', 'flush_period_s:=0.0')
    assert wait_for_node(node, 'recorder', executor=executor), recorder.output()
    for name, value in (('bag_path', str(tmp_path / 'other')), ('storage', 'sqlite3'),
                        ('overwrite', True), ('topics', ['handle_poses'])):
        result = _set(node, executor, name, value)
        assert not result.successful and result.reason, name
        assert name in result.reason or 'read-only' in result.reason, result.reason
    assert _get(node, executor, 'bag_path') == str(bag)
    assert _get(node, executor, 'storage') == 'mcap'
    assert _get(node, executor, 'overwrite') is False
    assert _get(node, executor, 'topics') == topics
    # flush_period_s 0 flushes only at close: once set to 0.2 s the metadata must catch up live.
    publisher = node.create_publisher(UInt32, '/dragon/counter', QoSProfile(depth=50))
    assert wait_for(lambda: publisher.get_subscription_count() > 0, liveness_s(0.3), executor)
    assert _set(node, executor, 'flush_period_s', 0.2).successful
    assert _set(node, executor, 'drain_limit_s', 1.5).successful
    assert _get(node, executor, 'flush_period_s') == 0.2
    for i in range(20):
        publisher.publish(UInt32(data=i))
    assert publisher.wait_for_all_acked(Duration(seconds=liveness_s(0.1)))
    assert wait_for(lambda: _metadata(bag).get('message_count') == 20, liveness_s(0.3),
                    executor), _metadata(bag)
    assert not (tmp_path / 'other').exists()
    code, _, output = recorder.interrupt()
    assert code == 0, output
    assert bag_readers.rosbags_counts(bag) == {'/dragon/counter': 20}
