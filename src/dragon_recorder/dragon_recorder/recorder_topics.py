"""
What the recorder records: topic entries of its ``topics`` parameter, parsed (no rclpy here).

An entry is ``name`` for a topic of the Bench Dragon graph, whose type and durability are known
from its last name component (``handle_poses``, ``dragon_state``, ``contacts``, ``plan``,
``markers``), or ``name:pkg/msg/Type`` for any other topic, optionally followed by
``:transient_local`` (the publisher keeps its last messages for late joiners) or ``:volatile``.
Service calls are topics too: ``<service>/_service_event`` of one of the graph's services
(``planner/coil_in_limit/_service_event``...) or ``name:pkg/srv/Srv_Event`` for any other
(the server must have introspection on). Names stay as given (relative names resolve in the
recorder's namespace). Every topic's messages are checked to decode as its type
(``decode_check``) but the frame streams of the graph's own kinematics (``UNCHECKED``).
"""

from dataclasses import dataclass
import re

from dragon_ros.graph_names import RECORDED, SERVICES, TOPICS

DEFAULT_TOPICS = RECORDED

# Type and durability of the graph's topics, by the last component of the name.
KNOWN_TOPICS = {t.name.rsplit('/', 1)[-1]: (t.msgtype, t.transient_local) for t in TOPICS}

# Services of the graph by their last name component; events on '<service>/_service_event'.
KNOWN_SERVICES = {s.name.rsplit('/', 1)[-1]: s.srvtype for s in SERVICES}
EVENT_TOPIC = '_service_event'

#: The graph's frame streams, encoded by its own kinematics node at up to 200 Hz: not
#: decode-checked (0.33 and 0.49 ms a frame, 90 and 140 times its write: the recorder's rate;
#: docs/bags.md). Every other topic is checked, contacts too (7 us a message).
UNCHECKED = ('handle_poses', 'dragon_state')

_NAME = re.compile(r'^~?/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')
_TYPE = re.compile(r'^[a-z][a-z0-9_]*/(msg/[A-Z][A-Za-z0-9]*|srv/[A-Z][A-Za-z0-9]*_Event)$')
_DURABILITY = {'transient_local': True, 'volatile': False}


@dataclass(frozen=True)
class TopicSpec:
    """One topic to record: name (as given), type 'pkg/msg/Type', publisher keeps last messages."""

    name: str
    msgtype: str
    transient_local: bool
    #: Whether each message is checked to decode as ``msgtype`` (``decode_check``).
    checked: bool = True

    @property
    def python_type(self):
        """
        Return the (module, class path) of the generated Python type.

        ('pkg.msg', 'Type') for a message, ('pkg.srv', 'Srv.Event') for a service event.
        """
        package, kind, cls = self.msgtype.split('/')
        if kind == 'srv':
            return package + '.srv', cls[:-len('_Event')] + '.Event'
        return package + '.msg', cls

    @property
    def service(self):
        """(package, service type name) of a service-event topic, else None."""
        package, kind, cls = self.msgtype.split('/')
        return (package, cls[:-len('_Event')]) if kind == 'srv' else None


def parse_topic(entry):
    """Parse one ``topics`` entry into a TopicSpec; ValueError with the reason if malformed."""
    if not isinstance(entry, str):
        raise ValueError('a topic entry must be a string, got %r' % (entry,))
    parts = entry.strip().split(':')
    name = parts[0]
    if not _NAME.match(name):
        raise ValueError("'%s' is not a valid topic name" % name)
    if len(parts) == 1:
        base = name.rsplit('/', 1)[-1]
        service = name.rsplit('/', 2)[-2] if name.count('/') >= 1 else ''
        if base == EVENT_TOPIC and service in KNOWN_SERVICES:
            return TopicSpec(name, KNOWN_SERVICES[service] + '_Event', False)
        if base not in KNOWN_TOPICS:
            raise ValueError("topic '%s' is not one of the graph's (%s, or <service>/%s of "
                             "%s): give its type as '%s:pkg/msg/Type'"
                             % (name, ', '.join(sorted(KNOWN_TOPICS)), EVENT_TOPIC,
                                ', '.join(sorted(KNOWN_SERVICES)), name))
        msgtype, transient_local = KNOWN_TOPICS[base]
        return TopicSpec(name, msgtype, transient_local, checked=base not in UNCHECKED)
    if len(parts) > 3:
        raise ValueError("topic entry '%s' has more than name:type:durability" % entry)
    msgtype = parts[1]
    if not _TYPE.match(msgtype):
        raise ValueError("'%s' is not a message type of the form pkg/msg/Type (or "
                         'pkg/srv/Srv_Event)' % msgtype)
    durability = parts[2] if len(parts) == 3 else 'volatile'
    if durability not in _DURABILITY:
        raise ValueError("durability must be 'transient_local' or 'volatile', got '%s'"
                         % durability)
    return TopicSpec(name, msgtype, _DURABILITY[durability])


def parse_topics(entries):
    """Parse all entries; at least one, no topic twice; return a tuple of TopicSpec."""
    specs = tuple(parse_topic(entry) for entry in entries)
    if not specs:
        raise ValueError('topics is empty: nothing to record')
    names = [spec.name for spec in specs]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise ValueError('topics listed twice: %s' % ', '.join(duplicates))
    return specs
