"""
The newest picture of the dragon for the page: CDR messages in, one JSON text out (no rclpy).

``put`` only stores the bytes (the ROS callback stays cheap whatever the rate); ``snapshot``
decodes the newest DragonState and ContactArray with ``rosbags`` when something changed and
caches the text, so the page server decodes at most once per change however many browsers
watch. The text is one JSON object:

  live           false when the graph is down or nothing arrived yet (the page says "no data")
  t              scenario time (s) of the frame
  head_speed     speed of handle 0 (m/s)
  handles        [x0, y0, x1, y1, ...] handle centres (m, dragon frame), 224 handles
  contacts       [[bench_a, bench_b], ...] touching pairs of the newest ContactArray
  min_clearance  least clearance (m) of that ContactArray, null before the first one
  contacts_t     its scenario time (s), null before the first one
  width, hole_offset  bench geometry (m), so the page draws the benches to scale

>>> from rosbags.typesys import get_typestore, Stores
>>> scene = Scene(get_typestore(Stores.ROS2_JAZZY), width=0.3, hole_offset=0.275)
>>> scene.snapshot()[1]
'{"live": false}'
"""

import json
import math
import threading

__all__ = ['Scene', 'STATE_TYPE', 'CONTACTS_TYPE']

STATE_TYPE = 'dragon_msgs/msg/DragonState'
CONTACTS_TYPE = 'dragon_msgs/msg/ContactArray'
_DIGITS = 4   # 0.1 mm: far below a pixel of any canvas, keeps a frame near 10 kB


def _finite_or_none(value):
    value = float(value)
    return value if math.isfinite(value) else None


class Scene:
    """
    Thread-safe holder of the graph's newest state and contacts.

    typestore: a rosbags typestore that knows dragon_msgs; width, hole_offset: bench geometry (m).
    """

    def __init__(self, typestore, width, hole_offset):
        self._typestore = typestore
        self._geometry = {'width': float(width), 'hole_offset': float(hole_offset)}
        self._lock = threading.Lock()
        self._raw = {}
        self._seq = 0
        self._graph_up = False
        self._cached = (-1, None)
        self._last_good = {}
        self.decode_errors = 0

    def put(self, msgtype, data):
        """Store the CDR bytes of a DragonState or ContactArray (other types: ValueError)."""
        if msgtype not in (STATE_TYPE, CONTACTS_TYPE):
            raise ValueError('the scene keeps %s and %s, not %s'
                             % (STATE_TYPE, CONTACTS_TYPE, msgtype))
        with self._lock:
            self._raw[msgtype] = bytes(data)
            self._seq += 1

    def set_graph_up(self, up):
        """Say whether the graph publishes; going down forgets the frame (the page: no data)."""
        with self._lock:
            if bool(up) != self._graph_up:
                self._graph_up = bool(up)
                self._seq += 1
                if not up:
                    self._raw.clear()
                    self._last_good.clear()

    def snapshot(self):
        """Return (sequence number, JSON text) of the newest picture; see the module docstring."""
        with self._lock:
            seq, raw, up = self._seq, dict(self._raw), self._graph_up
            if self._cached[0] == seq:
                return self._cached
        frame = self._frame(raw) if up else None
        text = json.dumps(frame if frame is not None else {'live': False})
        with self._lock:
            if self._seq == seq:
                self._cached = (seq, text)
        return seq, text

    def pairs(self, data):
        """Return the [(bench_a, bench_b), ...] of ContactArray bytes; ValueError if malformed."""
        try:
            msg = self._typestore.deserialize_cdr(bytes(data), CONTACTS_TYPE)
        except Exception as error:  # noqa: B902  rosbags raises several types on bad bytes
            raise ValueError('not a ContactArray: %s' % error) from None
        return [(int(c.bench_a), int(c.bench_b)) for c in msg.contacts]

    def _decode(self, raw, msgtype):
        data = raw.get(msgtype)
        if data is None:
            return self._last_good.get(msgtype)
        try:
            msg = self._typestore.deserialize_cdr(data, msgtype)
        except Exception:  # noqa: B902  a foreign publisher's garbage must not end the page
            self.decode_errors += 1
            return self._last_good.get(msgtype)
        self._last_good[msgtype] = msg
        return msg

    def _frame(self, raw):
        state = self._decode(raw, STATE_TYPE)
        if state is None or not state.handles:
            return None
        handles = []
        for pose in state.handles:
            handles += [round(pose.position.x, _DIGITS), round(pose.position.y, _DIGITS)]
        if not all(math.isfinite(v) for v in handles):
            return None
        frame = {'live': True, 't': _finite_or_none(state.scenario_time),
                 'head_speed': _finite_or_none(state.speeds[0]) if len(state.speeds) else None,
                 'handles': handles, 'contacts': [], 'min_clearance': None, 'contacts_t': None}
        frame.update(self._geometry)
        contacts = self._decode(raw, CONTACTS_TYPE)
        if contacts is not None:
            frame['contacts'] = [[int(c.bench_a), int(c.bench_b)] for c in contacts.contacts]
            frame['min_clearance'] = _finite_or_none(contacts.min_clearance)
            frame['contacts_t'] = _finite_or_none(contacts.scenario_time)
        return frame
