"""
Service calls in a bag: the service-event message types, and the calls read back (no rclpy).

With introspection on (Jazzy, ``configure_introspection``), a service publishes one message per
step of each call on ``<service>/_service_event``, of the type ``<pkg>/srv/<Srv>_Event`` that
rosidl generates for every service: ``service_msgs/ServiceEventInfo info`` (event type, stamp,
client GID, sequence number) plus at most one request and at most one response. A server
publishes REQUEST_RECEIVED and RESPONSE_SENT; a client with introspection would add REQUEST_SENT
and RESPONSE_RECEIVED.

In a bag, the channel of ``<service>/_service_event`` is typed ``<pkg>/msg/<Srv>Event``
(``bag_msgtype``), not ROS's ``<pkg>/srv/<Srv>_Event``; the CDR bytes are the same. Every reader
of a bag we know then decodes it from the bag's own definition: rosbags' ``get_types_from_msg``
files any ``<pkg>/srv/X`` it parses under ``<pkg>/srv/msg/X`` (so a reader looking the type up
by the channel's name fails), and the ros2msg parser of ``mcap-ros2-support`` (Foxglove's)
refuses a ``<pkg>/srv/...`` reference and any type name with an underscore that is not one of
rosidl's ``_Request``/``_Response``/action suffixes, ``_Event`` included (InvalidResourceName);
rosbag2's own raw .srv text is read by neither (ros2/rosbag2#2365). The Request and Response
parts are filed as messages ``<pkg>/msg/<Srv>_Request`` / ``_Response``, so the definition
refers to them as ``<pkg>/<Srv>_Request`` (``MSG: <pkg>/<Srv>_Request``), the form both
parsers accept. ``ros_msgtype`` maps a bag type back to the ROS one (the generated Python
class: ``dragon_msgs.srv.CoilInLimit_Event``); the recorder also lists the ROS type of every
such channel in the bag's metadata (custom_data ``dragon_ros_types``, JSON topic -> type).
``types_from_msgdef`` reads older bags too (types named ``<pkg>/srv/...`` there).
"""

from dataclasses import dataclass
import importlib
from pathlib import Path

from rosbags.typesys import get_types_from_msg

__all__ = ['ServiceCall', 'bag_msgtype', 'calls_from_events', 'deserialize', 'installed_class',
           'read_service_calls', 'register_srv', 'ros_msgtype', 'srv_types', 'types_from_msgdef',
           'EVENT_SUFFIX', 'ROS_TYPES_KEY']

EVENT_SUFFIX = '/_service_event'
REQUEST_SENT, REQUEST_RECEIVED, RESPONSE_SENT, RESPONSE_RECEIVED = range(4)
EVENT_INFO = 'service_msgs/msg/ServiceEventInfo'
ROS_TYPES_KEY = 'dragon_ros_types'


def bag_msgtype(msgtype):
    """
    Name a type as the bag does: ``pkg/srv/Srv_Event`` -> ``pkg/msg/SrvEvent``; others as given.

    >>> bag_msgtype('dragon_msgs/srv/CoilInLimit_Event'), bag_msgtype('std_msgs/msg/String')
    ('dragon_msgs/msg/CoilInLimitEvent', 'std_msgs/msg/String')
    """
    package, kind, name = msgtype.split('/')
    if kind == 'srv' and name.endswith('_Event'):
        return '%s/msg/%sEvent' % (package, name[:-len('_Event')])
    return msgtype


def ros_msgtype(msgtype, topic):
    """
    Return the ROS type of a bag channel (the inverse of ``bag_msgtype``).

    ``pkg/msg/SrvEvent`` on a ``*/_service_event`` topic is ``pkg/srv/Srv_Event``; any other
    type is its own.

    >>> ros_msgtype('dragon_msgs/msg/CoilInLimitEvent', '/dragon/planner/coil_in_limit'
    ...             '/_service_event')
    'dragon_msgs/srv/CoilInLimit_Event'
    """
    package, kind, name = msgtype.split('/')
    if topic.endswith(EVENT_SUFFIX) and kind == 'msg' and name.endswith('Event'):
        return '%s/srv/%s_Event' % (package, name[:-len('Event')])
    return msgtype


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

    The three types rosidl generates: ``name_Event`` (ServiceEventInfo ``info``,
    ``name_Request[<=1] request``, ``name_Response[<=1] response``) under ``package/srv/`` and
    as the bag names it (``bag_msgtype``), its parts under ``package/msg/`` (see the module
    docstring) and under ``package/srv/``.
    """
    lines = text.splitlines()
    separators = [i for i, line in enumerate(lines) if line.strip() == '---']
    if len(separators) != 1:
        raise ValueError('%s/srv/%s: a .srv needs exactly one --- line, found %d'
                         % (package, name, len(separators)))
    cut = separators[0]
    base = '%s/srv/%s' % (package, name)
    types, parts = {}, {}
    for part, text_part in (('_Request', lines[:cut]), ('_Response', lines[cut + 1:])):
        found = types_from_msgdef('\n'.join(text_part) + '\n', base + part)
        # get_types_from_msg files the part under <pkg>/srv/msg/: file it as a message.
        parts[part] = found.pop('%s/srv/msg/%s%s' % (package, name, part))
        found['%s/msg/%s%s' % (package, name, part)] = parts[part]
        types.update(found)
    types.update(types_from_msgdef(
        '%s info\n%s/msg/%s_Request[<=1] request\n%s/msg/%s_Response[<=1] response\n'
        % (EVENT_INFO, package, name, package, name), base + '_Event'))
    # The parts under their ROS names too (type hashes, lookups by the name rosidl gives them),
    # the Event under the name the bag gives it.
    for part in ('_Request', '_Response'):
        types[base + part] = parts[part]
    types[bag_msgtype(base + '_Event')] = types[base + '_Event']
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
        try:
            cls = installed_class(msgtype)
        except (ImportError, AttributeError):
            raise SerdeError('%s: rosbags cannot read it and its Python type is not importable'
                             % msgtype) from None
        from rclpy.serialization import deserialize_message
        return deserialize_message(bytes(raw), cls)


def installed_class(msgtype, topic=EVENT_SUFFIX):
    """
    Return the generated Python class of ``msgtype`` (a ROS or a bag type name).

    ``pkg/kind/Name`` is ``Name`` of module ``pkg.kind`` (``pkg.srv`` holds ``Srv_Event`` too);
    a bag's ``pkg/msg/SrvEvent`` that ``pkg.msg`` lacks is taken as a service event.
    ImportError / AttributeError when it is not installed.
    """
    package, kind, name = msgtype.split('/')
    module = importlib.import_module('%s.%s' % (package, kind))
    if not hasattr(module, name):
        package, kind, name = ros_msgtype(msgtype, topic).split('/')
        module = importlib.import_module('%s.%s' % (package, kind))
    return getattr(module, name)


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
