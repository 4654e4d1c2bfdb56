"""
QoS the user can override on the hot topics (an adapter module: it imports rclpy).

Publishers and subscriptions created here accept the ROS 2 parameters
``qos_overrides.<fully qualified topic>.<publisher|subscription>.<history|depth|reliability>``
(``QoSOverridingOptions.with_default_policies``), e.g. under ``-r __ns:=/dragon``::

    -p qos_overrides./dragon/handle_poses.publisher.reliability:=best_effort
    -p qos_overrides./dragon/handle_poses.subscription.depth:=10

The parameters are read-only: they are read once, when the endpoint is created. The topic in
the name is the resolved one (namespace included, ``~/plan`` of the planner is
``/dragon/planner/plan``). An invalid override (a policy value rclpy does not know, a wrong type,
a depth below 1 with keep_last) is refused with ``QosOverrideError`` naming the parameter: the
node does not start (the nodes' ``main`` exits with code 2, a configuration error the start
script does not restart), because a stack that asked for other QoS than it gets would fail
silently.
"""

import warnings
import weakref

from rcl_interfaces.msg import SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSPolicyKind, QoSProfile
from rclpy.qos import ReliabilityPolicy
from rclpy.qos_overriding_options import InvalidQosOverridesError, QoSOverridingOptions

from .errors import ConfigError
from .graph_names import SERVICE_QUEUE, topic as graph_topic
from .rclpy_private import override_value, parameter_overrides

__all__ = ['QosOverrideError', 'incompatibilities', 'policy_name', 'publisher',
           'publisher_profile', 'service_profile', 'subscription']


class QosOverrideError(ConfigError):
    """A ``qos_overrides.*`` parameter is invalid; the node cannot start."""


def _check(qos):
    if qos.history == HistoryPolicy.KEEP_LAST and qos.depth < 1:
        return SetParametersResult(successful=False,
                                   reason='depth must be >= 1 with keep_last, got %d' % qos.depth)
    return SetParametersResult(successful=True)


_PROBLEMS = weakref.WeakKeyDictionary()


def incompatibilities(node):
    """Return the incompatible-QoS reports of ``node``'s endpoints so far (texts, in order)."""
    return list(_PROBLEMS.get(node, ()))


def policy_name(status):
    """Name the policy of an incompatible-QoS event ('DURABILITY', or 'policy N' if unknown)."""
    try:
        return QoSPolicyKind(status.last_policy_kind).name
    except ValueError:
        return 'policy %s' % status.last_policy_kind


def _on_incompatible(node, kind, name, tolerated=()):
    def callback(status):
        policy = policy_name(status)
        if policy in tolerated:     # met by another endpoint of the node on purpose
            return
        text = ('the %s of %s met an endpoint with incompatible QoS (%s, %d so far): no '
                'messages flow between them' % (kind, name, policy, status.total_count))
        problems = _PROBLEMS.setdefault(node, [])
        problems.append(text)
        del problems[:-10]
        node.get_logger().error(text, throttle_duration_sec=5.0)
    return callback


def _overriding_options(topic):
    """Return the QoSOverridingOptions of ``topic``: durability too where the registry says."""
    try:
        durability = graph_topic(topic.lstrip('~/')).durability_overridable
    except KeyError:   # not a topic of the graph's registry: the default policies
        durability = False
    if not durability:
        return QoSOverridingOptions.with_default_policies(callback=_check)
    return QoSOverridingOptions([QoSPolicyKind.HISTORY, QoSPolicyKind.DEPTH,
                                 QoSPolicyKind.RELIABILITY, QoSPolicyKind.DURABILITY],
                                callback=_check)


def _create(node, factory, kind, topic, qos, *args, tolerated=(), **kwargs):
    name = node.resolve_topic_name(topic)
    given = sorted('%s:=%r' % (key, override_value(node, key))
                   for key in parameter_overrides(node)
                   if key.startswith('qos_overrides.%s.%s.' % (name, kind)))
    if 'event_callbacks' not in kwargs:   # a mismatch is an ERROR here and on /diagnostics
        events = (PublisherEventCallbacks if kind == 'publisher'
                  else SubscriptionEventCallbacks)
        kwargs['event_callbacks'] = events(
            incompatible_qos=_on_incompatible(node, kind, name, tolerated))
    try:
        with warnings.catch_warnings():
            # rclpy warns of a depth of 0 before the check below refuses it with the reason.
            warnings.simplefilter('ignore', UserWarning)
            # rclpy writes the overrides into the profile it is given: never the module's own.
            return factory(*args, qos.__class__(**_profile_fields(qos)),
                           qos_overriding_options=_overriding_options(topic), **kwargs)
    except (RuntimeError, InvalidQosOverridesError, ParameterException, ValueError) as error:
        raise QosOverrideError('invalid QoS override for the %s of %s (%s): %s' % (
            kind, name, ', '.join(given) or 'no override given', error)) from None


def _profile_fields(qos):
    return {field: getattr(qos, field) for field in (
        'history', 'depth', 'reliability', 'durability', 'lifespan', 'deadline', 'liveliness',
        'liveliness_lease_duration', 'avoid_ros_namespace_conventions')}


def publisher(node, msg_type, topic, qos, **kwargs):
    """``node.create_publisher`` whose QoS the ``qos_overrides.<topic>.publisher.*`` can change."""
    return _create(node, node.create_publisher, 'publisher', topic, qos, msg_type, topic,
                   **kwargs)


def subscription(node, msg_type, topic, callback, qos, **kwargs):
    """
    ``node.create_subscription`` with ``qos_overrides.<topic>.subscription.*`` applied.

    ``tolerated`` (keyword): policy names ('DURABILITY') whose incompatibility is not reported,
    because another reader of the node meets those publishers.
    """
    return _create(node, node.create_subscription, 'subscription', topic, qos, msg_type, topic,
                   callback, **kwargs)


def publisher_profile(name):
    """Return the QoS of the graph's publisher of topic ``name`` (``graph_names.TOPICS``)."""
    entry = graph_topic(name)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=entry.depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if entry.transient_local
                                  else DurabilityPolicy.VOLATILE))


def service_profile():
    """Return the QoS of every service of the graph: reliable, SERVICE_QUEUE requests deep."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SERVICE_QUEUE,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
