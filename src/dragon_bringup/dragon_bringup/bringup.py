"""
The start script ``dragon_bringup``: the Bench Dragon graph as supervised processes, no launch.

Starts kinematics, collision and planner (the recorder with ``--record PATH``, the viewer with
``--view``: its page and Foxglove addresses are printed once its /diagnostics say them) from their
installed executables (``processes``: resolved as ``ros2 run`` does), each with
``--ros-args -r __ns:=/dragon --params-file <shared dragon.yaml>``,
then ``--params-file`` of each ``--params FILE``, then a generated file that repeats the user's
values for the node followed by the options' (--scenario, -p NODE.PARAM:=VALUE ...): rcl's own
precedence would let the shared file's per-node sections beat a ``-p`` (see params_layers).
Layers, later winning: dragon.yaml, --params files in order, options.
Children inherit the environment with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless it was set
(``processes.child_env``).

Prints one line per event (started, up, died and restarting, gave up, stopped) and a status table
once the graph is up. A dead node is restarted with exponential backoff; after --max-failures
deaths within 30 s (or a configuration-error exit, code 2) it is given up on, and the whole graph
comes down. SIGINT / SIGTERM / --duration: everything stops within 5 s, recorder last; then a
bag at --record PATH (or a sibling PATH_N) that a recorder could not close is repaired.
SIGUSR1 prints the status table; SIGUSR2 dumps every thread's stack to stderr (for a hang).

Exit codes: 0 after a normal stop, 1 when the graph could not start or a node was given up on,
2 for bad command-line arguments.
"""

import argparse
import faulthandler
import json
import math
import os
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time

from dragon_kinematics.inputs import DRAGON_BY_NAME
from dragon_report.dragon_params import dragon_from_params
from dragon_ros import domain_id
from dragon_ros.params_layers import dump_sections, layered_params, load_params_file
from dragon_ros.signal_flags import SignalFlag

from .bringup_args import check_qos_matches, route
from .processes import child_env, ExecutableNotFound, keep_discovery_local, NAMESPACE
from .processes import node_argv, NODES
from .processes import shared_params_file
from .supervisor import ChildSpec, GraphError, RestartPolicy, Supervisor

STOP_TIMEOUT_S = 5.0
#: How long (s) the probe listens before it may say "graph up": a DDS participant that misses
#: another's first announcements finds it at the next periodic one (Fast DDS: every 3 s; seen
#: here: a fresh participant listed a running graph's nodes after 0.03-3.08 s, idle or loaded).
DISCOVERY_SETTLE_S = 4.0
RECORDER = 'recorder'
VIEWER = 'viewer'
GRAPH_NODES = tuple(n.name for n in NODES if n.name not in (RECORDER, VIEWER))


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
        'start or a node was given up on, 2 bad arguments. SIGUSR1 prints the status.')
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
    parser.add_argument('--quiet', action='store_true', help="do not echo the nodes' output")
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


def node_specs(args, overrides_path, params_file=None, env=None):
    """
    Return the ChildSpec of every node ``args`` asks for (GraphError if one is missing).

    Writes the generated overrides file (see the module docstring) to ``overrides_path``.
    """
    try:
        user_files = [load_params_file(path) for path in args.params]
    except ValueError as error:
        raise GraphError(str(error)) from None
    params_file = params_file or shared_params_file()
    extra = {n.name: [] for n in NODES}
    if args.scenario:
        extra['kinematics'].append('scenario:=%s' % args.scenario)
    if args.time_scale is not None:
        extra['kinematics'].append('time_scale:=%r' % args.time_scale)
    if args.sim_time:
        # Kinematics is the clock; it cannot follow its own /clock (dragon_ros.sim_clock).
        extra['kinematics'].append('publish_clock:=true')
        for name in extra:
            if name != 'kinematics':
                extra[name].append('use_sim_time:=true')
    if args.record:
        # JSON quoting is YAML quoting: the path stays a string whatever it looks like.
        extra['recorder'].append('bag_path:=%s' % json.dumps(os.path.abspath(args.record)))
        if args.storage:
            extra['recorder'].append('storage:=%s' % args.storage)
        if args.overwrite:
            extra['recorder'].append('overwrite:=true')
    names = chosen_nodes(args)
    chosen = sorted((n for n in NODES if n.name in names), key=lambda n: names.index(n.name))
    # The graph's own readers of the poses (collision, recorder) match before the first frame,
    # so the bag and the contacts start at t_start, named: any other subscriber (a test's, an
    # echo) must not make up their number. A user -p below still wins.
    readers = [n.name for n in chosen if n.name in ('collision', RECORDER)]
    if readers:
        extra['kinematics'].append('wait_for_readers:=%s' % json.dumps(readers))
    for node, assignment in args.routed:
        extra[node].append(assignment)
    if not chosen:
        raise GraphError('every node is switched off: nothing to start')
    env = child_env(env)
    try:
        layers = {NAMESPACE + '/' + n.name: layered_params(NAMESPACE + '/' + n.name, user_files,
                                                           extra[n.name])
                  for n in chosen}
    except ValueError as error:
        raise GraphError(str(error)) from None
    with open(overrides_path, 'w') as stream:
        stream.write(dump_sections(layers))
    specs = []
    for n in chosen:
        files = [params_file] + [os.path.abspath(path) for path in args.params]
        if layers[NAMESPACE + '/' + n.name]:
            files.append(overrides_path)
        try:
            argv = node_argv(n.package, n.executable, params_files=files)
        except ExecutableNotFound as error:
            raise GraphError(str(error)) from None
        specs.append(ChildSpec(n.name, tuple(argv), env, stop_group=int(n.name == RECORDER)))
    return specs


class RosProbe:
    """
    Tell whether a node is in the ROS graph, and who else runs under the namespace.

    A hidden node of this process (its name carries this pid) lists the graph's nodes and hears
    /diagnostics, where every node of the graph says who it is (``dragon_ros.namesakes``): a
    node under the namespace from another process than ours is a stranger (another graph); the
    viewer says there where to watch it (``dragon_ros.diagnostics.viewer_addresses``).
    A node killed with SIGKILL stays in the graph until DDS notices (its participant's lease), so
    right after such a restart "up" may mean the old entry, and a restart before "graph up" is
    announced holds the announcement until the old entry is gone (a name listed twice is taken
    for another graph's node until then); it is exact for normal starts.
    """

    def __init__(self, namespace=NAMESPACE):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        from dragon_ros.diagnostics import DIAGNOSTICS_QOS
        from diagnostic_msgs.msg import DiagnosticArray
        keep_discovery_local()  # this process joins the graph on the children's terms
        self._rclpy = rclpy
        self._namespace = namespace
        self._context = rclpy.Context()
        rclpy.init(args=[], context=self._context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.created = time.monotonic()   # discovery counts from here (DISCOVERY_SETTLE_S)
        self._node = rclpy.create_node('_dragon_bringup_%d' % os.getpid(),
                                       context=self._context, enable_rosout=False,
                                       start_parameter_services=False)
        self._lock = threading.Lock()
        self._heard = {}   # (fqn, host, pid) -> identity dict, from /diagnostics
        self._viewers = {}   # (host, pid) -> (page URL, Foxglove URL), from /diagnostics
        self._node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                       DIAGNOSTICS_QOS)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._spinner = threading.Thread(target=self._spin, name='probe', daemon=True)
        self._spinner.start()

    def _spin(self):
        while self._context.ok():
            try:
                self._executor.spin_once(timeout_sec=0.1)
            except Exception:  # noqa: B902  shutting down under us
                return

    def _on_diagnostics(self, array):
        from dragon_ros.diagnostics import viewer_addresses
        from dragon_ros.namesakes import status_identities
        with self._lock:
            for who in status_identities(array):
                self._heard[(who['node'], who['host'], who['pid'])] = who
            for viewer in viewer_addresses(array):
                self._viewers[(viewer.get('host'), viewer.get('pid'))] = (
                    viewer['page_url'], viewer['foxglove_url'])

    def __call__(self, name):
        with self._lock:
            return (name, self._namespace) in self._node.get_node_names_and_namespaces()

    def twice_in_graph(self, names):
        """Return the fully qualified names of ``names`` the ROS graph lists more than once."""
        with self._lock:
            listed = self._node.get_node_names_and_namespaces()
        return sorted('%s/%s' % (self._namespace, name) for name in set(names)
                      if listed.count((name, self._namespace)) > 1)

    def heard_from(self, pids):
        """Return the fully qualified names of our nodes (``pids``) heard on /diagnostics."""
        host = socket.gethostname()
        with self._lock:
            return {who['node'] for who in self._heard.values()
                    if who['host'] == host and who['pid'].isdigit() and int(who['pid']) in pids}

    def viewer_addresses(self, pids):
        """Return (page URL, Foxglove WebSocket URL) of our viewer (one of ``pids``), or None."""
        host = socket.gethostname()
        with self._lock:
            return next((urls for (where, pid), urls in self._viewers.items()
                         if where == host and str(pid).isdigit() and int(pid) in pids), None)

    def strangers(self, pids, before=None):
        """
        Name the nodes under the namespace heard on /diagnostics that are not ``pids``.

        ``before`` (UNIX s): only those started before it, i.e. of a graph that was there first.
        """
        from dragon_ros.namesakes import strangers
        with self._lock:
            heard = list(self._heard.values())
        return strangers(heard, self._namespace, set(pids), socket.gethostname(), before)

    def close(self):
        """Destroy the node and shut the context down."""
        with self._lock:
            self._rclpy.try_shutdown(context=self._context)
        self._spinner.join(1.0)
        self._executor.shutdown()
        self._node.destroy_node()


def status_table(statuses):
    """Format ChildStatus rows as a readable table."""
    lines = ['  %-11s %-11s %-8s %s' % ('node', 'state', 'pid', 'restarts')]
    for s in statuses:
        lines.append('  %-11s %-11s %-8s %d%s' % (s.name, s.state, s.pid or '-', s.restarts,
                                                  ('  ' + s.reason) if s.state == 'failed'
                                                  else ''))
    return '\n'.join(lines)


def _repair_left_bags(path):
    """
    Repair the bags a recorder left unfinished at ``path`` and its numbered siblings.

    Left unfinished: the recorder was killed, or stopped before it got to repair them itself (a
    restart still importing). A stopped graph leaves readable bags, with what was flushed.
    """
    parent, name = os.path.split(os.path.abspath(path))
    if not os.path.isdir(parent):
        return
    from dragon_recorder.bag_writer import is_unfinished_bag, repair_bag  # rosbags: if recording
    candidates = [name] + sorted(d for d in os.listdir(parent) if d.startswith(name + '_'))
    for candidate in candidates:
        bag = os.path.join(parent, candidate)
        try:
            if is_unfinished_bag(bag) and repair_bag(bag):
                _say('repaired %s, left unfinished by a recorder that did not close it: readable,'
                     ' with what it had flushed' % bag)
        except (OSError, ValueError) as error:
            _say('could not repair %s: %s' % (bag, error))


def _say(text):
    print('dragon_bringup: ' + text, flush=True)


def main(argv=None):
    """Run the graph; see the module docstring for options and exit codes."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        check_args(args)
    except ValueError as error:   # before any node starts: the usage and exit code 2
        parser.error(str(error))
    unusable = domain_id.problem()
    if unusable:   # every node would refuse it; Fast DDS would end this process in the probe
        _say('cannot start the graph: %s' % unusable)
        return 1
    stop, show = SignalFlag(), SignalFlag()
    previous = {sig: signal.signal(sig, stop.raise_flag)
                for sig in (signal.SIGINT, signal.SIGTERM)}
    previous[signal.SIGUSR1] = signal.signal(signal.SIGUSR1, show.raise_flag)
    faulthandler.register(signal.SIGUSR2, all_threads=True)
    probe = graph = None
    workdir = tempfile.mkdtemp(prefix='dragon_bringup_')
    try:
        try:
            specs = node_specs(args, os.path.join(workdir, 'overrides.yaml'))
            policy = RestartPolicy(max_failures=args.max_failures)
        except (GraphError, ValueError) as error:
            _say('cannot start the graph: %s' % error)
            return 1
        try:
            probe = RosProbe()
        except Exception as error:  # noqa: B902  without a probe "up" means "alive 1 s"
            _say('no ROS graph probe (%s): a node counts as up once alive for 1 s' % error)

        def echo(name, line):
            if not args.quiet:
                print('[%s] %s' % (name, line), file=sys.stderr, flush=True)
        graph = Supervisor(specs, policy, probe=probe, echo=echo,
                           on_event=lambda name, message: _say('%s %s' % (name, message)))
        started = time.monotonic()
        try:
            graph.start()
        except GraphError as error:
            _say('cannot start the graph: %s' % error)
            return 1
        _say('started %s under %s' % (', '.join(s.name for s in specs), NAMESPACE))
        return _supervise(graph, args, stop, show, started, probe)
    finally:
        if graph is not None and graph.started:
            t0 = time.monotonic()
            graph.stop(STOP_TIMEOUT_S)
            _say('all stopped in %.2f s\n%s'
                 % (time.monotonic() - t0, status_table(graph.status())))
            if args.record:
                _repair_left_bags(args.record)
        if probe is not None:
            probe.close()
        shutil.rmtree(workdir, ignore_errors=True)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        faulthandler.unregister(signal.SIGUSR2)


def _supervise(graph, args, stop, show, started, probe=None):
    end = None   # --duration counts from "graph up": the playback's wall time, not start-up
    # Never before "up" may be said (DISCOVERY_SETTLE_S): a node late is late after that.
    ready_deadline = started + max(args.ready_timeout, DISCOVERY_SETTLE_S)
    announced = warned = viewer_said = False
    own = set()   # every pid our children ever had: a restarted node's old reports are ours
    since = time.time() - (time.monotonic() - started)   # our start, UNIX s
    while not stop.is_set():
        if graph.failed():
            for s in graph.failed():
                _say('gave up on %s: %s' % (s.name, s.reason))
            return 1
        now = time.monotonic()
        statuses = graph.status()
        own |= {s.pid for s in statuses if s.pid}
        # A graph that was there before ours started: ours is the second one, and stops.
        first = probe.strangers(own, before=since) if probe is not None else []
        if first:
            _say('another graph runs under %s in ROS_DOMAIN_ID %s: %s; not starting a second '
                 'one beside it (their topics would mix): stop it, or use another '
                 'ROS_DOMAIN_ID' % (NAMESPACE, os.environ.get('ROS_DOMAIN_ID', '0'),
                                    ', '.join(first)))
            return 1
        # One that started after ours: it stops itself (the check above); say it was seen.
        others = probe.strangers(own) if probe is not None else []
        if others and not warned:
            warned = True
            _say('WARNING: another graph started under %s in this ROS domain: %s; their topics '
                 'mix with ours' % (NAMESPACE, ', '.join(others)))
        addresses = probe.viewer_addresses(own) if probe is not None else None
        if addresses and not viewer_said:   # said even with --quiet: how to watch the graph
            viewer_said = True
            _say('viewer: page %s  Foxglove WebSocket %s' % addresses)
        if not announced:
            if all(s.state == 'up' for s in statuses) and _reporting(probe, own, statuses):
                announced = True
                _say('graph up in %.1f s\n%s' % (now - started, status_table(statuses)))
            elif now > ready_deadline:
                announced = True
                twice = probe.twice_in_graph([s.name for s in statuses]) if probe else []
                _say('not every node appeared within %g s%s; still running\n%s'
                     % (args.ready_timeout, '; in the ROS graph twice (another node of the '
                        'name, not ours): ' + ', '.join(twice) if twice else '',
                        status_table(statuses)))
            if announced and args.duration is not None:
                end = now + args.duration
        if show.is_set():
            show.clear()
            _say('status after %.1f s\n%s' % (now - started, status_table(graph.status())))
        if end is not None and now >= end:
            _say('duration of %g s reached' % args.duration)
            return 0
        stop.wait(0.1)
    _say('stopping on signal')
    return 0


def _reporting(probe, own, statuses):
    """
    Whether every node was heard on /diagnostics and no name of theirs is in the graph twice.

    A node of another graph under our namespace is usually heard on /diagnostics before ours
    are; on a loaded machine it can be heard later (seen: ours after 2.2 s, the other graph's
    not yet), but the graph already lists its name a second time. Both need the other graph's
    participants discovered, which can take one DDS announcement period (seen: "graph up" 1.8
    s after start, the running graph heard 0.3 s later), so "up" also waits until the probe has
    listened for ``DISCOVERY_SETTLE_S``: a stranger is heard and refused first, and "up" is
    never said beside someone else's graph.
    """
    if probe is None:
        return True
    if time.monotonic() - probe.created < DISCOVERY_SETTLE_S:
        return False
    if probe.twice_in_graph([s.name for s in statuses]):
        return False
    return {NAMESPACE + '/' + s.name for s in statuses} <= probe.heard_from(own)


if __name__ == '__main__':
    sys.exit(main())
