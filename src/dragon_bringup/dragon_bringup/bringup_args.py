"""
The start script's ``-p`` overrides routed to their nodes, and its arguments checked before start.

A ``-p`` is one of three kinds (no rclpy here):

- ``NODE.PARAM:=VALUE``: one parameter of one node (``kinematics.publish_rate_hz:=50``);
- ``KEY:=VALUE`` with a key of the dragon description (``width:=0.36``): every node, the dragon
  being the graph's; a dragon key for one node only is refused (that node would compute for
  another dragon);
- ``qos_overrides./dragon/<topic>.<publisher|subscription>.<history|depth|reliability>:=VALUE``
  (the form rclpy documents): the node that publishes the topic, or each node of the graph
  that subscribes to it (``dragon_ros.graph_names``). A topic, side or policy the graph does
  not have is refused with the valid ones, and so is a reliability that would leave the
  topic's publisher and one of its readers without a match (a best-effort publisher reaches no
  reliable reader: the graph would be "up" with nothing flowing).

Every refusal is a ``ValueError`` whose text the start script prints with its usage (exit 2),
before any node starts.

>>> route('width:=0.36', ('kinematics', 'collision'))
[('kinematics', 'width:=0.36'), ('collision', 'width:=0.36')]
>>> route('qos_overrides./dragon/handle_poses.publisher.depth:=5', ('kinematics', 'collision'))
[('kinematics', 'qos_overrides./dragon/handle_poses.publisher.depth:=5')]
"""

from dragon_kinematics.inputs import DRAGON_BY_NAME
from dragon_ros.graph_names import NAMESPACE, NODE_NAMES, TOPICS
from dragon_ros.params_layers import parse_assignment

__all__ = ['QOS_POLICIES', 'check_qos_matches', 'route']

#: The policies ``QoSOverridingOptions.with_default_policies`` makes overridable, and values.
QOS_POLICIES = {'history': ('keep_last', 'keep_all', 'system_default'),
                'depth': None,   # an integer >= 1
                'reliability': ('reliable', 'best_effort', 'system_default'),
                # only where the registry says (graph_names.Topic.durability_overridable)
                'durability': ('volatile', 'transient_local', 'system_default')}
#: The nodes whose endpoints take qos_overrides (the viewer reads best effort on purpose).
OVERRIDABLE = ('kinematics', 'collision', 'planner', 'recorder')
QOS_PREFIX = 'qos_overrides.'


def route(text, chosen):
    """
    Return ``[(node, 'name:=value')]``: where the ``-p`` ``text`` goes among ``chosen`` nodes.

    Raises ValueError with the reason (see the module docstring).
    """
    name, value = parse_assignment(text)
    if name.startswith(QOS_PREFIX):
        return [(node, text) for node in _qos_nodes(name, value) if node in chosen]
    node, dot, rest = name.partition('.')
    if name in DRAGON_BY_NAME:
        return [(n, text) for n in chosen]
    known = list(NODE_NAMES)
    if not dot or node not in known:
        raise ValueError('-p %s: expected NODE.PARAM:=VALUE (NODE one of %s), a key of the '
                         'dragon (%s) or qos_overrides.<topic>.<publisher|subscription>.'
                         '<policy>:=VALUE' % (text, ', '.join(known),
                                              ', '.join(DRAGON_BY_NAME)))
    if rest in DRAGON_BY_NAME:
        raise ValueError("-p %s: '%s' is a key of the dragon, the same for every node: give it "
                         'as -p %s:=%s' % (text, rest, rest, text.partition(':=')[2]))
    return [(node, '%s:=%s' % (rest, text.partition(':=')[2]))]


def _qos_nodes(name, value):
    """Return the nodes a ``qos_overrides.<topic>.<side>.<policy>`` parameter belongs to."""
    body = name[len(QOS_PREFIX):]
    topic, _, tail = body.rpartition('.')
    topic, _, side = topic.rpartition('.')
    policy = tail
    entries = {NAMESPACE + '/' + t.name: t for t in TOPICS}
    if topic not in entries:
        raise ValueError('-p %s: no topic %s in the graph (its topics: %s)'
                         % (name, topic or '(none)', ', '.join(sorted(entries))))
    if side not in ('publisher', 'subscription'):
        raise ValueError("-p %s: the side must be 'publisher' or 'subscription', got '%s'"
                         % (name, side))
    if policy not in QOS_POLICIES:
        raise ValueError('-p %s: the overridable policies are %s, got %s'
                         % (name, ', '.join(QOS_POLICIES), policy))
    entry = entries[topic]
    if policy == 'durability' and not entry.durability_overridable:
        raise ValueError('-p %s: durability is overridable only on %s'
                         % (name, ', '.join(NAMESPACE + '/' + t.name for t in TOPICS
                                            if t.durability_overridable)))
    allowed = QOS_POLICIES[policy]
    if allowed is None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError('-p %s: depth must be an integer >= 1, got %r' % (name, value))
    elif value not in allowed:
        raise ValueError('-p %s: %s must be one of %s, got %r'
                         % (name, policy, ', '.join(allowed), value))
    nodes = [entry.publisher] if side == 'publisher' else list(entry.subscribers)
    return [n for n in nodes if n in OVERRIDABLE]


def check_qos_matches(routed, chosen):
    """
    Refuse reliability overrides after which a topic's publisher reaches none of some reader.

    ``routed``: ``[(node, 'name:=value')]`` of every override. A best-effort publisher does not
    match a reliable subscription (rmw: incompatible QoS, nothing delivered).
    """
    reliability = {}
    for node, text in routed:
        name, value = parse_assignment(text)
        if name.startswith(QOS_PREFIX) and name.endswith('.reliability'):
            reliability[(node, name.rsplit('.', 2)[0], name.rsplit('.', 2)[1])] = value
    for topic in TOPICS:
        key = QOS_PREFIX + NAMESPACE + '/' + topic.name
        if reliability.get((topic.publisher, key, 'publisher')) != 'best_effort':
            continue
        strict = [n for n in topic.subscribers if n in chosen and n in OVERRIDABLE
                  and reliability.get((n, key, 'subscription')) != 'best_effort']
        if strict:
            raise ValueError(
                'a best_effort publisher of %s/%s reaches no reliable subscription, and %s '
                'subscribe reliably: add -p %s.subscription.reliability:=best_effort or keep '
                'the publisher reliable' % (NAMESPACE, topic.name, ', '.join(strict), key))
