"""
Service calls in the bag: introspection events of the planner, recorded and read back.

The event definitions built for rosbags are checked against rosidl's own: a CoilInLimit_Event
serialized by rclpy deserializes to the same fields, and the RIHS01 hashes equal the ones rosidl
generated (Request and Response; see below for the Event). Then the planner
(``service_introspection:=contents``) and the recorder run as their installed executables,
this process calls ``coil_in_limit`` twice (one good request, one refused)
and the bag read back holds both calls, paired, each request stamped between the times this
process sent it and got the answer (the node clock is the system clock here).
"""

import json
import os
import time

from graph_helpers import call_service, wait_for, wait_for_node
import pytest
import yaml

pytestmark = pytest.mark.graph


def _share(package):
    from ament_index_python.packages import get_package_share_directory
    return get_package_share_directory(package)


def _recorded(bag):
    """Messages the recorder's last flush counted (its provisional metadata.yaml), else 0."""
    try:
        with open(os.path.join(bag, 'metadata.yaml')) as stream:
            return int(yaml.safe_load(stream)['rosbag2_bagfile_information']['message_count'])
    except (OSError, KeyError, TypeError, ValueError):
        return 0


def test_event_definitions_match_rosidl():
    from dragon_recorder.service_events import register_srv
    from dragon_msgs.srv import CoilInLimit
    from rclpy.serialization import serialize_message
    from rosbags.typesys import get_typestore, Stores
    from service_msgs.msg import ServiceEventInfo
    typestore = get_typestore(Stores.ROS2_JAZZY)
    from dragon_recorder.bag_writer import register_msg_dir
    register_msg_dir(typestore, 'dragon_msgs', os.path.join(_share('dragon_msgs'), 'msg'))
    srv_dir = os.path.join(_share('dragon_msgs'), 'srv')
    assert register_srv(typestore, 'dragon_msgs', srv_dir, 'CoilInLimit') == (
        'dragon_msgs/srv/CoilInLimit_Event')
    event = CoilInLimit.Event()
    event.info.event_type = ServiceEventInfo.RESPONSE_SENT
    event.info.stamp.sec, event.info.stamp.nanosec = 12, 345
    event.info.client_gid = list(range(16))
    event.info.sequence_number = 7
    response = CoilInLimit.Response(success=True, message='ok', time=412.5, bench_a=0, bench_b=8)
    response.state.scenario_time = 412.5
    response.state.speeds, response.state.segments = [1.0, 2.0], [0, 0]
    event.response = [response]
    back = typestore.deserialize_cdr(serialize_message(event), 'dragon_msgs/srv/CoilInLimit_Event')
    assert (back.info.event_type, back.info.stamp.sec, back.info.stamp.nanosec) == (2, 12, 345)
    assert list(back.info.client_gid) == list(range(16)) and back.info.sequence_number == 7
    assert len(back.request) == 0 and len(back.response) == 1
    got = back.response[0]
    assert (got.success, got.message, got.time, got.bench_a, got.bench_b) == (
        True, 'ok', 412.5, 0, 8)
    assert got.state.scenario_time == 412.5 and list(got.state.speeds) == [1.0, 2.0]
    with open(os.path.join(srv_dir, 'CoilInLimit.json')) as stream:
        hashes = {h['type_name']: h['hash_string'] for h in json.load(stream)['type_hashes']}
    # The Event's own hash differs: rosbags hashes ServiceEventInfo's char[16] as char, rosidl as
    # uint8 (same bytes on the wire).
    for suffix in ('_Request', '_Response'):
        name = 'dragon_msgs/srv/CoilInLimit' + suffix
        assert typestore.hash_rihs01(name) == hashes[name], name


def test_calls_are_recorded_and_read_back(processes, ros_node, tmp_path):
    from dragon_recorder.service_events import read_service_calls
    from dragon_msgs.srv import CoilInLimit
    node, executor = ros_node
    bag = tmp_path / 'bag'
    planner = processes('dragon_planner', 'planner_node', '-p', 'service_introspection:=contents')
    recorder = processes('dragon_recorder', 'recorder_node', '-p', 'bag_path:=%s' % bag, '-p',
                         "topics:=['planner/coil_in_limit/_service_event']", '-p',
                         'flush_period_s:=0.2')
    assert wait_for_node(node, 'planner', timeout=30.0, executor=executor), planner.output()
    client = node.create_client(CoilInLimit, '/dragon/planner/coil_in_limit')
    # The graph shows the recorder before the planner's event writer has matched it: warm-up
    # calls until the recorder's provisional metadata counts their events.
    warm_up = CoilInLimit.Request(pitch=0.6)

    def recorded():
        assert call_service(node, executor, client, warm_up, timeout=60.0) is not None
        return wait_for(lambda: _recorded(bag) >= 2, 2.0, executor)
    assert wait_for(recorded, 60.0), recorder.output()
    seen = []
    for request in (CoilInLimit.Request(pitch=0.55, head_speed=1.0),
                    CoilInLimit.Request(pitch=-1.0)):
        sent = time.time_ns()
        answer = call_service(node, executor, client, request, timeout=60.0)
        seen.append((sent, time.time_ns()))
        assert answer is not None
    code, _, output = recorder.interrupt(timeout=10.0)
    assert code == 0, output
    calls = read_service_calls(bag)
    assert {c.service for c in calls} == {'/dragon/planner/coil_in_limit'}, output
    assert all(c.request.pitch == 0.6 for c in calls[:-2])
    calls = calls[-2:]
    good, bad = calls
    assert (good.request.pitch, good.request.head_speed) == (0.55, 1.0)
    assert good.response.success and (good.response.bench_a, good.response.bench_b) == (0, 8)
    assert good.response.time == pytest.approx(412.473838, abs=1e-6)
    assert bad.request.pitch == -1.0 and not bad.response.success
    assert 'pitch' in bad.response.message
    assert good.client_gid == bad.client_gid and bad.sequence_number == good.sequence_number + 1
    # The server stamps RESPONSE_SENT after the response is out: that stamp may follow even
    # what this process did next, so only the request's stamp is bracketed.
    for call, (sent, received) in zip(calls, seen):
        assert sent <= call.request_ns <= received and call.request_ns <= call.response_ns
        assert call.duration_s == (call.response_ns - call.request_ns) * 1e-9
