"""
The viewer node in a running graph: the Foxglove protocol seen from a client, misbehaving clients.

The client is the ``websockets`` library speaking the Foxglove WebSocket protocol (JSON control
messages, binary message data: opcode 1, uint32 subscription id, uint64 log time, payload) under
the subprotocol name the SDK's server accepts, ``foxglove.sdk.v1`` (it refuses the older
``foxglove.websocket.v1`` with HTTP 400); the
payload is decoded by ``rclpy.serialization`` and, separately, by rosbags from the schema text the
server advertised. Poses are compared with the kinematics core at the state's own time. Time
bounds are liveness bounds (each wait takes a few seconds at most here).
"""

import asyncio
import json
import re
import struct

from dragon_bringup.processes import shared_params_file as shared_params
from graph_helpers import NAMESPACE as NS, wait_for
import numpy as np
import pytest

pytestmark = pytest.mark.graph

SUBPROTOCOL = 'foxglove.sdk.v1'
LIVENESS_S = 60.0


def start_viewer(processes):
    """Start the viewer on free ports; return (process, Foxglove URL, page URL)."""
    proc = processes('dragon_viewer', 'viewer_node', '--params-file', shared_params(),
                     '-p', 'foxglove_port:=0', '-p', 'page_port:=0')
    pattern = re.compile(r'(ws://127\.0\.0\.1:\d+).*(http://127\.0\.0\.1:\d+/)')
    assert wait_for(lambda: pattern.search(proc.output()), LIVENESS_S), proc.output()
    fox, page = pattern.search(proc.output()).groups()
    return proc, fox, page


def start_kinematics(processes, t_start, t_end, rate_hz=10.0):
    return processes('dragon_kinematics', 'kinematics_node', '--params-file', shared_params(),
                     '-p', 't_start:=%r' % t_start, '-p', 't_end:=%r' % t_end,
                     '-p', 'publish_rate_hz:=%r' % rate_hz)


async def fox_connect(url):
    from websockets.asyncio.client import connect
    ws = await connect(url, subprotocols=[SUBPROTOCOL], max_size=None, close_timeout=1.0)
    assert ws.subprotocol == SUBPROTOCOL
    return ws


async def advertised(ws, topics):
    """Read control messages until every topic of ``topics`` is advertised; {topic: channel}."""
    channels, info = {}, None
    while not set(topics) <= set(channels):
        message = json.loads(await asyncio.wait_for(ws.recv(), LIVENESS_S))
        if message['op'] == 'serverInfo':
            info = message
        elif message['op'] == 'advertise':
            channels.update({c['topic']: c for c in message['channels']})
    return channels, info


async def message_data(ws, subscription_id):
    """Return (log time ns, payload) of the next binary MessageData of ``subscription_id``."""
    while True:
        data = await asyncio.wait_for(ws.recv(), LIVENESS_S)
        if isinstance(data, bytes) and data[0] == 1:
            sub, log_time = struct.unpack_from('<IQ', data, 1)
            if sub == subscription_id:
                return log_time, data[13:]


async def subscribe(ws, channels, topic, subscription_id):
    await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
        {'id': subscription_id, 'channelId': channels[topic]['id']}]}))


def rosbags_decode(channel, payload):
    """Decode with rosbags from the advertised schema alone (not from our typestore)."""
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    store = get_typestore(Stores.EMPTY)
    schema_name = channel['schemaName']
    text = channel['schema']
    parts = re.split(r'^=+\s*$', text, flags=re.M)
    types = get_types_from_msg(parts[0], schema_name)
    for part in parts[1:]:
        head, _, body = part.strip().partition('\n')
        name = head.removeprefix('MSG: ').strip()
        package, _, cls = name.partition('/')
        types.update(get_types_from_msg(body, '%s/msg/%s' % (package, cls.split('/')[-1])))
    store.register(types)
    return store.deserialize_cdr(payload, schema_name)


def test_foxglove_client_gets_224_poses_as_cdr(processes):
    from dragon_kinematics.scenarios import coil_in
    from dragon_msgs.msg import DragonState
    from geometry_msgs.msg import PoseArray
    from rclpy.serialization import deserialize_message
    viewer, fox_url, _ = start_viewer(processes)
    start_kinematics(processes, 100.0, 400.0)
    poses_topic, state_topic = NS + '/handle_poses', NS + '/dragon_state'

    async def client():
        ws = await fox_connect(fox_url)
        channels, info = await advertised(ws, [poses_topic, state_topic,
                                               NS + '/viewer/contact_markers'])
        assert info is not None
        for topic in (poses_topic, state_topic):
            assert channels[topic]['encoding'] == 'cdr'
            assert channels[topic]['schemaEncoding'] == 'ros2msg'
        assert channels[poses_topic]['schemaName'] == 'geometry_msgs/msg/PoseArray'
        await subscribe(ws, channels, poses_topic, 1)
        await subscribe(ws, channels, state_topic, 2)
        _, poses = await message_data(ws, 1)
        _, state = await message_data(ws, 2)
        await ws.close()
        return channels, poses, state
    channels, poses_cdr, state_cdr = asyncio.run(client())
    poses = deserialize_message(poses_cdr, PoseArray)
    assert len(poses.poses) == 224 and poses.header.frame_id == 'dragon'
    other = rosbags_decode(channels[poses_topic], poses_cdr)
    assert len(other.poses) == 224
    assert [p.position.x for p in other.poses] == [p.position.x for p in poses.poses]
    state = deserialize_message(state_cdr, DragonState)
    assert 100.0 <= state.scenario_time <= 400.0 and len(state.handles) == 224
    expected = coil_in().state(np.array([state.scenario_time])).positions[:, 0, :]
    got = np.array([[p.position.x, p.position.y] for p in state.handles])
    np.testing.assert_allclose(got, expected, atol=1e-9)
    assert rosbags_decode(channels[state_topic], state_cdr).scenario_time == state.scenario_time
    assert viewer.popen.poll() is None


def test_foxglove_clients_that_misbehave_disturb_nobody(processes):
    viewer, fox_url, page_url = start_viewer(processes)
    start_kinematics(processes, 100.0, 400.0, rate_hz=20.0)
    topic = NS + '/handle_poses'

    async def scenario():
        good = await fox_connect(fox_url)
        channels, _ = await advertised(good, [topic])
        await subscribe(good, channels, topic, 7)
        first, _ = await message_data(good, 7)
        idle = await fox_connect(fox_url)           # subscribes to nothing, reads nothing
        garbage = await fox_connect(fox_url)
        await garbage.send('{"op": "subscribe", "subscriptions": "all of them"}')
        await garbage.send('not json at all {{{')
        await garbage.send(b'\x02\xff\xff\xff\xffjunk')
        await garbage.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': 1, 'channelId': 999999}]}))
        rude = await fox_connect(fox_url)
        rude_channels, _ = await advertised(rude, [topic])
        await subscribe(rude, rude_channels, topic, 1)
        await message_data(rude, 1)
        rude.transport.abort()                      # gone mid-stream, no closing handshake
        times = [(await message_data(good, 7))[0] for _ in range(10)]
        assert times[0] > first and times == sorted(times)
        late = await fox_connect(fox_url)           # a new client is still served
        late_channels, _ = await advertised(late, [topic])
        await subscribe(late, late_channels, topic, 3)
        await message_data(late, 3)
        for ws in (good, late, garbage):
            await ws.close()
        idle.transport.abort()
    asyncio.run(scenario())
    assert viewer.popen.poll() is None, viewer.output()


def test_bringup_view_starts_the_viewer_and_prints_both_addresses():
    import urllib.request
    from graph_helpers import Bringup
    script = Bringup('--view', '--no-planner', '--no-collision', '--quiet', '-p',
                     'viewer.foxglove_port:=0', '-p', 'viewer.page_port:=0')
    try:
        pattern = re.compile(r'dragon_bringup: viewer: page (http://127\.0\.0\.1:\d+/)  '
                             r'Foxglove WebSocket (ws://127\.0\.0\.1:\d+)')
        assert wait_for(lambda: pattern.search(script.output()), LIVENESS_S), script.output()
        page, fox = pattern.search(script.output()).groups()
        with urllib.request.urlopen(page, timeout=LIVENESS_S) as answer:
            assert b'<canvas id="view"' in answer.read()

        async def advertise():
            ws = await fox_connect(fox)
            channels, _ = await advertised(ws, [NS + '/handle_poses'])
            await ws.close()
            return channels
        assert asyncio.run(advertise())[NS + '/handle_poses']['encoding'] == 'cdr'
        code, _ = script.interrupt()
        assert code == 0, script.output()
    finally:
        script.close()
