"""
The start script's command line: its options, its ``-p`` routed to the nodes, checks before start.

``build_parser`` is the interface (``--help``); ``check_args`` refuses what cannot work before
any node starts (the usage and exit code 2). A ``-p`` is one of three kinds (no rclpy here):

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

import argparse
import math
import os

from dragon_kinematics.inputs import DRAGON_BY_NAME
from dragon_report.dragon_params import dragon_from_params
from dragon_ros.graph_names import NAMESPACE, NODE_NAMES, TOPICS
from dragon_ros.params_layers import load_params_file, parse_assignment

from .graph_probe import DISCOVERY_SETTLE_S

__all__ = ['GRAPH_NODES', 'QOS_POLICIES', 'RECORDER', 'VIEWER', 'build_parser', 'check_args',
           'check_qos_matches', 'chosen_nodes', 'route']

RECORDER = 'recorder'
VIEWER = 'viewer'
#: The nodes that run unless switched off (``--no-NODE``); the recorder and viewer on request.
GRAPH_NODES = tuple(n for n in NODE_NAMES if n not in (RECORDER, VIEWER))

#: The policies ``QoSOverridingOptions.with_default_policies`` makes overridable, and values.
QOS_POLICIES = {'history': ('keep_last', 'keep_all', 'system_default'),
                'depth': None,   # an integer >= 1
                'reliability': ('reliable', 'best_effort', 'system_default'),
                # only where the registry says (graph_names.Topic.durability_overridable)
                'durability': ('volatile', 'transient_local', 'system_default')}
#: The nodes whose endpoints take qos_overrides (the viewer reads best effort on purpose).
OVERRIDABLE = ('kinematics', 'collision', 'planner', 'recorder')
QOS_PREFIX = 'qos_overrides.'


def _seconds(text):
    value = float(text)
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError('must be a positive number of seconds, got %s' % text)
    return value


def _time_scale(text):
    value = float(text)
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError('must be finite and >= 0, got %s' % text)
    return value


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError('must be an integer >= 1, got %s' % text)
    return value


def build_parser():
    """Build the command-line interface."""
    parser = argparse.ArgumentParser(
        prog='dragon_bringup', description='Start the Bench Dragon graph under %s.' % NAMESPACE,
        epilog='Exit codes: 0 normal stop (SIGINT, SIGTERM, --duration), 1 the graph could not '
        'start (another one runs in this domain and namespace...) or a node was given up on, '
        '2 bad arguments, 3 normal stop after a node ended for good on the way (the recorder on '
        'a full disk). SIGUSR1 prints the status.')
    parser.add_argument('--scenario', choices=('coil_in', 'turnaround'),
                        help='scenario the kinematics node plays')
    parser.add_argument('--time-scale', type=_time_scale,
                        help='scenario seconds per second (kinematics time_scale)')
    parser.add_argument('--sim-time', action='store_true',
                        help='the scenario time is ROS time: kinematics publishes /clock, the '
                        'other nodes run with use_sim_time')
    parser.add_argument('--duration', type=_seconds, metavar='SECONDS',
                        help='stop everything SECONDS after the graph is up, i.e. after SECONDS '
                        'of playback (default: run until SIGINT)')
    parser.add_argument('--record', metavar='PATH', help='record the graph into the bag PATH')
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), help='bag storage plugin')
    parser.add_argument('--overwrite', action='store_true',
                        help='let the recorder replace an existing bag at PATH')
    parser.add_argument('--params', metavar='FILE', action='append', default=[],
                        help='a parameters file applied after the shared one (repeatable)')
    parser.add_argument('-p', dest='overrides', metavar='NODE.PARAM:=VALUE', action='append',
                        default=[], help='one parameter of one node; KEY:=VALUE for a key of '
                        'the dragon (every node); qos_overrides./dragon/TOPIC.SIDE.POLICY:=VALUE '
                        'for the nodes of that topic')
    for name in GRAPH_NODES:
        parser.add_argument('--no-' + name, action='store_true',
                            help='do not start the %s node' % name)
    parser.add_argument('--ready-timeout', type=_seconds, default=60.0, metavar='SECONDS',
                        help='how long to wait for every node to appear in the graph '
                        '(at least the %g s discovery settle before "graph up")'
                        % DISCOVERY_SETTLE_S)
    parser.add_argument('--max-failures', type=_positive_int, default=4, metavar='N',
                        help='deaths of one node within 30 s after which it is given up on')
    parser.add_argument('--view', action='store_true',
                        help='also start the viewer (Foxglove WebSocket server and a live page) '
                        'and print both addresses')
    parser.add_argument('--quiet', action='store_true',
                        help="echo only the nodes' warnings and errors")
    return parser


def chosen_nodes(args):
    """Return the names of the nodes ``args`` starts, in start order."""
    names = [n for n in GRAPH_NODES if not getattr(args, 'no_' + n)]
    return names + ([RECORDER] if args.record else []) + ([VIEWER] if args.view else [])


def check_args(args):
    """
    Check what can be checked before any node starts; ValueError with the option to use.

    Fills ``args.routed`` ([(node, 'name:=value')] of every ``-p``, ``bringup_args.route``).
    """
    if not args.record and (args.storage or args.overwrite):
        raise ValueError('--storage and --overwrite need --record PATH')
    chosen = chosen_nodes(args)
    args.routed = [pair for text in args.overrides for pair in route(text, chosen)]
    check_qos_matches(args.routed, chosen)
    for path in args.params:
        load_params_file(path)   # a missing or malformed file is named
    dragon_from_params(args.params, [t for t in args.overrides
                                     if t.partition(':=')[0] in DRAGON_BY_NAME])
    if args.record and os.path.lexists(args.record) and not args.overwrite:
        raise ValueError('--record %s: that path exists; add --overwrite to replace it (only a '
                         'bag directory is ever replaced) or choose another PATH' % args.record)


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
