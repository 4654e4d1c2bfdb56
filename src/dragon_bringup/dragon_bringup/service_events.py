"""
Service calls in a bag: the service-event message types, and the calls read back (no rclpy).

With introspection on (Jazzy, ``configure_introspection``), a service publishes one message per
step of each call on ``<service>/_service_event``, of the type ``<pkg>/srv/<Srv>_Event`` that
rosidl generates for every service: ``service_msgs/ServiceEventInfo info`` (event type, stamp,
client GID, sequence number) plus at most one request and at most one response. A server
publishes REQUEST_RECEIVED and RESPONSE_SENT; a client with introspection would add REQUEST_SENT
and RESPONSE_RECEIVED.

rosbags' Jazzy typestore has ServiceEventInfo but none of the generated types of our services,
and its .msg parser files every type it parses under ``<pkg>/msg/``. ``srv_types`` builds the
Request, Response and Event definitions from the .srv text and keeps them under ``<pkg>/srv/``
(``types_from_msgdef`` does the same for definitions read back from a bag), so the bag holds the
types under their real names and ``ros2 bag`` / Foxglove read them as a rosbag2 bag's.
"""

from dataclasses import dataclass
import importlib
from pathlib import Path

from rosbags.typesys import get_types_from_msg

__all__ = ['ServiceCall', 'calls_from_events', 'deserialize', 'read_service_calls', 'register_srv',
           'srv_types', 'types_from_msgdef', 'EVENT_SUFFIX']

EVENT_SUFFIX = '/_service_event'
REQUEST_SENT, REQUEST_RECEIVED, RESPONSE_SENT, RESPONSE_RECEIVED = range(4)
EVENT_INFO = 'service_msgs/msg/ServiceEventInfo'


def _srv_names(value):
    """
    Fix rosbags' names of service types everywhere in a types dict (nested tuples).

    rosbags files the parts of ``pkg/srv/X`` under ``pkg/srv/msg/`` and writes them back as
    ``pkg/srv/X_Request`` in the bag's definition text, which is right for the Request and
    Response. The types a .srv refers to by relative name land there too, but they are messages
    (``pkg/msg/T``), and the Event is the topic's type, ``pkg/srv/X_Event``.
    """
    if isinstance(value, str):
        head, sep, tail = value.partition('/srv/msg/')
        if not sep or tail.endswith(('_Request', '_Response')):
            return value
        return head + ('/srv/' if tail.endswith('_Event') else '/msg/') + tail
    if isinstance(value, (tuple, list)):
        return type(value)(_srv_names(v) for v in value)
    return value


def types_from_msgdef(text, msgtype):
    """
    ``get_types_from_msg`` for any type of a bag, service types (``pkg/srv/X``) included.

    >>> sorted(types_from_msgdef('bool data', 'std_srvs/srv/SetBool_Event'))
    ['std_srvs/srv/SetBool_Event']
    """
    types = get_types_from_msg(text, msgtype)
    return {_srv_names(name): _srv_names(definition) for name, definition in types.items()}


def srv_types(package, name, text):
    """
    Return the rosbags types of service ``package/srv/name`` from its .srv ``text``.

    The three types rosidl generates: ``name_Request``, ``name_Response`` and ``name_Event``
    (ServiceEventInfo ``info``, ``name_Request[<=1] request``, ``name_Response[<=1] response``).
    """
    lines = text.splitlines()
    separators = [i for i, line in enumerate(lines) if line.strip() == '---']
    if len(separators) != 1:
        raise ValueError('%s/srv/%s: a .srv needs exactly one --- line, found %d'
                         % (package, name, len(separators)))
    cut = separators[0]
    base = '%s/srv/%s' % (package, name)
    types = {}
    types.update(types_from_msgdef('\n'.join(lines[:cut]) + '\n', base + '_Request'))
    types.update(types_from_msgdef('\n'.join(lines[cut + 1:]) + '\n', base + '_Response'))
    types.update(types_from_msgdef(
        '%s info\n%s_Request[<=1] request\n%s_Response[<=1] response\n'
        % (EVENT_INFO, base, base), base + '_Event'))
    # The parts under their ROS names too (type hashes, lookups by the name rosidl gives them).
    for part in ('_Request', '_Response'):
        types[base + part] = types['%s/srv/msg/%s%s' % (package, name, part)]
    return types


def deserialize(typestore, raw, msgtype):
    """
    Deserialize CDR bytes of ``msgtype`` with rosbags; rclpy's deserializer if rosbags refuses.

    Fast CDR (the bytes rmw puts on the wire, and so in the bag) aligns to 8 after the length of
    an EMPTY sequence of 8-byte primitives; rosbags 0.11 does not, and then refuses the message
    (a refused CoilInLimit answers an empty DragonState: ``speeds`` empty, ``segments`` after).
    Such a message is read with the generated Python type instead, when it is importable.
    """
    from rosbags.serde import SerdeError
    try:
        return typestore.deserialize_cdr(raw, msgtype)
    except SerdeError:
        package, kind, name = msgtype.split('/')
        if kind == 'srv':  # Srv_Event -> Srv.Event
            name = '.'.join(name.rsplit('_', 1))
        try:
            from rclpy.serialization import deserialize_message
            cls = importlib.import_module('%s.%s' % (package, kind))
            for attribute in name.split('.'):
                cls = getattr(cls, attribute)
        except (ImportError, AttributeError):
            raise SerdeError('%s: rosbags cannot read it and its Python type is not importable'
                             % msgtype) from None
        return deserialize_message(bytes(raw), cls)


def register_srv(typestore, package, srv_dir, name):
    """Register ``srv_dir/name.srv`` of ``package`` in ``typestore``; return the Event type."""
    path = Path(srv_dir) / ('%s.srv' % name)
    if not path.is_file():
        raise ValueError('no service definition %s (is package %s installed?)' % (path, package))
    typestore.register(srv_types(package, name, path.read_text()))
    return '%s/srv/%s_Event' % (package, name)


@dataclass(frozen=True)
class ServiceCall:
    """
    One call a server answered, paired from its REQUEST_RECEIVED and RESPONSE_SENT events.

    Stamps are the server's clock (ns); ``duration_s`` = response stamp - request stamp.
    ``request`` / ``response``: the deserialized messages (None with METADATA introspection).
    """

    service: str
    client_gid: str
    sequence_number: int
    request_ns: int
    response_ns: int
    request: object = None
    response: object = None

    @property
    def duration_s(self):
        """Seconds from request received to response sent (server clock)."""
        return (self.response_ns - self.request_ns) * 1e-9


def _stamp_ns(stamp):
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def calls_from_events(events):
    """
    Pair server events into ServiceCall objects, in the order of their responses.

    ``events``: iterable of (service name, Event message) with ``info``, ``request`` and
    ``response`` fields as deserialized by rosbags or rclpy. A request without its response
    (still running when the bag closed) is left out; so are client-side events.
    """
    pending, calls = {}, []
    for service, event in events:
        info = event.info
        key = (service, bytes(info.client_gid).hex(), int(info.sequence_number))
        if info.event_type == REQUEST_RECEIVED:
            pending[key] = (_stamp_ns(info.stamp), event.request[0] if len(event.request)
                            else None)
        elif info.event_type == RESPONSE_SENT and key in pending:
            request_ns, request = pending.pop(key)
            calls.append(ServiceCall(key[0], key[1], key[2], request_ns, _stamp_ns(info.stamp),
                                     request, event.response[0] if len(event.response)
                                     else None))
    return calls


def read_service_calls(bag_path):
    """Read every ``*/_service_event`` topic of a bag (rosbags) and pair the calls."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_typestore, Stores
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag_path) as reader:
        connections = [c for c in reader.connections if c.topic.endswith(EVENT_SUFFIX)]
        types = {}
        for connection in connections:
            types.update(types_from_msgdef(connection.msgdef.data, connection.msgtype))
        typestore.register(types)

        def events():
            for connection, _, raw in reader.messages(connections=connections):
                yield (connection.topic[:-len(EVENT_SUFFIX)],
                       deserialize(typestore, raw, connection.msgtype))
        return calls_from_events(events()) if connections else []
