"""
Reading a finished bag back with rosbags: messages per topic, every message deserialized.

The bag's own message definitions register the dragon_msgs types, so nothing of this workspace
is needed to read it (as a user elsewhere would, see the README). The recorder's gap report
(messages it never received, from the publishers' sequence numbers) is read from the bag's
metadata (custom_data ``dragon_recorder_gaps``).
"""

import json
from pathlib import Path

from dragon_ros.graph_names import topic as graph_topic
import numpy as np
import yaml

GAPS_KEY = 'dragon_recorder_gaps'


def read_gaps(path):
    """
    Return the recorder's gap report of a bag: {topic: {lost, gaps, before_first, ...}}.

    None when the bag holds none (written by another recorder, or an older one).
    """
    try:
        with open(Path(path) / 'metadata.yaml', encoding='utf-8') as stream:
            info = yaml.safe_load(stream)['rosbag2_bagfile_information']
        return json.loads((info.get('custom_data') or {})[GAPS_KEY])
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError):
        return None


class _Phase:
    """The states and contacts of one playback (between two paths in the bag)."""

    def __init__(self):
        self.contacts = {'frames': 0, 'frames_in_contact': 0}
        self.states, self.pairs = [], {}

    def add(self, msgtype, msg):
        if msgtype == 'dragon_msgs/msg/ContactArray':
            self.contacts['frames'] += 1
            self.contacts['frames_in_contact'] += int(len(msg.contacts) > 0)
            self.contacts['scenario_time'] = float(msg.scenario_time)
            self.contacts['min_clearance'] = float(msg.min_clearance)
            self.pairs[float(msg.scenario_time)] = {k for c in msg.contacts
                                                    for k in (c.bench_a, c.bench_b)}
        elif msgtype == 'dragon_msgs/msg/DragonState':
            self.states.append((float(msg.scenario_time), [(p.position.x, p.position.y)
                                                           for p in msg.handles]))

    def frames(self):
        states = self.states
        return {'times': np.array([t for t, _ in states]),
                'positions': (np.array([p for _, p in states]).reshape(len(states), -1, 2)
                              if states else np.zeros((0, 0, 2))),
                'touching': [self.pairs.get(t, set()) for t, _ in states]}


#: The topic on which the kinematics says which route it started playing.
ROUTE_TOPIC = '/' + graph_topic('kinematics/route').name


def read_bag(path):
    """
    Read a bag back with rosbags, deserializing every message with the bag's own definitions.

    Returns (counts: topic -> (msgtype, messages, lost: messages the recorder reports it never
    received on that topic, between received ones or before the first, None without a report),
    errors: list of str, contacts: dict with the
    collision node's last frame: scenario_time, min_clearance, frames_in_contact, frames: dict
    of the animation's arrays: times (T,) s, positions (T, H, 2) m of the DragonState messages,
    touching: per state the benches of the ContactArray of the same scenario time; calls: the
    service calls the graph answered, as dicts for the report, in the order of their answers).

    A route the kinematics played (``kinematics/route``; in a bag without that topic, any
    ``nav_msgs/Path``: a path of the client's own) starts a new playback: ``frames`` and
    ``contacts`` describe what was played before the first one, and ``frames['path']`` (when
    there is one) the same arrays, plus ``frames_in_contact``, for what was played after the
    last one.
    """
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_typestore, Stores
    from .service_events import deserialize, read_service_calls, types_from_msgdef
    typestore = get_typestore(Stores.ROS2_JAZZY)
    counts, errors = {}, []
    phases = [_Phase()]
    with Reader(path) as reader:
        types = {}
        for conn in reader.connections:
            if conn.msgtype not in typestore.types and conn.msgdef.data:
                types.update(types_from_msgdef(conn.msgdef.data, conn.msgtype))
        if types:
            typestore.register(types)
        for conn in reader.connections:
            counts[conn.topic] = [conn.msgtype, 0]
        routes = [c.topic for c in reader.connections if c.topic.endswith(ROUTE_TOPIC)]
        for conn, _, raw in reader.messages():
            counts[conn.topic][1] += 1
            try:
                msg = deserialize(typestore, raw, conn.msgtype)
            except Exception as error:  # noqa: B902 - every failure is reported, not raised
                errors.append('%s: %s: %s' % (conn.topic, type(error).__name__, error))
                continue
            if conn.topic in routes or not routes and conn.msgtype == 'nav_msgs/msg/Path':
                phases.append(_Phase())
            else:
                phases[-1].add(conn.msgtype, msg)
        total = sum(c[1] for c in counts.values())
        if total != reader.message_count:
            errors.append('read %d messages, metadata says %d' % (total, reader.message_count))
    contacts, frames = phases[0].contacts, phases[0].frames()
    if len(phases) > 1:
        frames['path'] = dict(phases[-1].frames(),
                              frames_in_contact=phases[-1].contacts['frames_in_contact'])
    try:
        calls = [call_row(call) for call in read_service_calls(path)]
    except Exception as error:  # noqa: B902 - reported, not raised
        calls = []
        errors.append('service events: %s: %s' % (type(error).__name__, error))
    gaps = read_gaps(path)
    lost = {} if gaps is None else {topic: int(g.get('lost', 0)) + int(g.get('before_first', 0))
                                    for topic, g in gaps.items()}
    counts = {k: (v[0], v[1], lost.get(k, 0) if gaps is not None else None)
              for k, v in counts.items()}
    return counts, errors, contacts, frames, calls


def call_row(call):
    """One ServiceCall as the report shows it (plain values; times from the event stamps)."""
    response = call.response
    return {'service': call.service, 'request_ns': call.request_ns,
            'duration_s': call.duration_s,
            'success': None if response is None else bool(response.success),
            'message': '' if response is None else str(response.message)[:120]}
