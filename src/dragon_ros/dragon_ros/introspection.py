"""
Service introspection for the dragon's nodes: parameter ``service_introspection``.

``off`` (default), ``metadata`` or ``contents``: with the last two every service of the node
publishes its calls on ``<service>/_service_event`` (``<pkg>/srv/<Srv>_Event``: the event type,
the node-clock stamp, client GID and sequence number; with ``contents`` also the request and the
response), so a recorder can put the calls into a bag. Read-only: chosen at start; a value other
than these three is refused with the reason and ``off`` is used.

Stamps follow the node clock, i.e. /clock under ``use_sim_time``.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.service_introspection import ServiceIntrospectionState

from .parameters import descriptor
from .rclpy_private import override_value

__all__ = ['EVENT_QOS', 'MODES', 'PARAMETER', 'introspect']

PARAMETER = 'service_introspection'
MODES = {'off': ServiceIntrospectionState.OFF,
         'metadata': ServiceIntrospectionState.METADATA,
         'contents': ServiceIntrospectionState.CONTENTS}
# Each call gives two events (request received, response sent) in quick succession: a history of
# 100 lets a reliable reader that stalls for a while still get every call.
EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)


def introspect(node, services):
    """Declare ``service_introspection`` on ``node``, apply it to ``services``; return the mode."""
    desc = descriptor('Service events on <service>/_service_event: off, metadata (event, stamp, '
                      'client, sequence) or contents (also request and response)', str,
                      read_only=True)
    given = override_value(node, PARAMETER, 'off')
    refused = not (isinstance(given, str) and given in MODES)
    mode = node.declare_parameter(PARAMETER, 'off', desc, ignore_override=refused).value
    if refused:
        node.get_logger().error("refused parameter '%s' at start: %r is not one of %s; using "
                                "'off'" % (PARAMETER, given, ', '.join(MODES)))
    for service in services:
        service.configure_introspection(node.get_clock(), EVENT_QOS, MODES[mode])
    return mode
