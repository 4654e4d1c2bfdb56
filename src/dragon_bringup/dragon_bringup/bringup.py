"""
The start script ``dragon_bringup``: the Bench Dragon graph as supervised processes, no launch.

Starts kinematics, collision and planner (the recorder with ``--record PATH``, the viewer with
``--view``: its page and Foxglove addresses are printed once its /diagnostics say them) from their
installed executables (``processes``: resolved as ``ros2 run`` does), each with
``--ros-args -r __ns:=/dragon`` and its parameter files (``graph_specs``: the shared dragon.yaml,
each ``--params FILE``, the options; later winning); the options are ``bringup_args``, the view
of the ROS graph that says "up" and refuses a second graph is ``graph_probe``. Children
inherit the environment with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless it was set
(``processes.child_env``).

Before any node starts it takes the host's lock of its ROS domain and namespace
(``graph_lock``): a second start script there exits 1 naming the first one's pid, however close
together they started. Prints one line per event (started, up, died and restarting, gave up,
ended, stopped) and a status table once the graph is up. A dead node is restarted with
exponential backoff; after --max-failures deaths within 30 s (or a configuration-error exit,
code 2) it is given up on, and the whole graph comes down. A node that ends for good (exit
code 3: the recorder on a full disk) is not restarted and the others run on. SIGINT / SIGTERM
/ --duration: everything stops within 5 s, recorder last; then a bag at --record PATH (or a
sibling PATH_N) that a recorder could not close is repaired. SIGUSR1 prints the status table;
SIGUSR2 dumps every thread's stack to stderr (for a hang).

Exit codes: 0 after a normal stop, 1 when the graph could not start or a node was given up on,
2 for bad command-line arguments, 3 after a normal stop of a graph in which a node ended for
good on the way (its reason was printed: a recording stopped early, its bag readable).
"""

import faulthandler
import os
import shutil
import signal
import sys
import tempfile
import time

from dragon_ros import domain_id
from dragon_ros.signal_flags import SignalFlag

from . import graph_lock
from .bringup_args import build_parser, check_args
from .graph_probe import DISCOVERY_SETTLE_S, reporting, RosProbe
from .graph_specs import node_specs
from .processes import NAMESPACE
from .supervisor import GraphError, RestartPolicy, Supervisor

STOP_TIMEOUT_S = 5.0
#: How long (s) past the ready timeout "graph up" waits for nodes that are up but not yet heard.
HEARD_WAIT_S = 10.0
#: Exit code after a run in which a node ended for good (the recorder on a full disk).
EXIT_NODE_ENDED = 3
#: The node log lines --quiet still echoes: rclpy's severities that need a look.
_NOT_QUIETED = ('[WARN]', '[ERROR]', '[FATAL]')


def status_table(statuses):
    """Format ChildStatus rows as a readable table."""
    lines = ['  %-11s %-11s %-8s %s' % ('node', 'state', 'pid', 'restarts')]
    for s in statuses:
        lines.append('  %-11s %-11s %-8s %d%s' % (s.name, s.state, s.pid or '-', s.restarts,
                                                  ('  ' + s.reason) if s.state in
                                                  ('failed', 'ended') else ''))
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
    from dragon_recorder.bag_paths import is_unfinished_bag, repair_bag  # rosbags: if recording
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
    try:   # held until every node is down; the kernel lets it go if this process dies
        lock = graph_lock.take(NAMESPACE)
    except graph_lock.GraphLocked as error:
        _say('cannot start the graph: %s' % error)
        return 1
    except OSError as error:
        lock = None
        _say('WARNING: no graph lock (%s): a second graph started at the same moment in this '
             'domain and namespace would not be refused' % error)
    try:
        return _run(args)
    finally:
        if lock is not None:
            lock.release()


def _run(args):
    """Start, supervise and stop the graph (its lock held); return the exit code."""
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
            # --quiet keeps what needs a look (rclpy's WARN, ERROR and FATAL lines).
            if not args.quiet or line.startswith(_NOT_QUIETED):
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
    ended = set()
    while not stop.is_set():
        if graph.failed():
            for s in graph.failed():
                _say('gave up on %s: %s' % (s.name, s.reason))
            return 1
        ended |= {s.name for s in graph.ended()}   # said by the supervisor; the others run on
        now = time.monotonic()
        statuses = [s for s in graph.status() if s.name not in ended]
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
            announced = _announce(probe, own, statuses, now - started, now > ready_deadline,
                                  now > ready_deadline + HEARD_WAIT_S, args.ready_timeout)
            if announced and args.duration is not None:
                end = now + args.duration
        if show.is_set():
            show.clear()
            _say('status after %.1f s\n%s' % (now - started, status_table(graph.status())))
        if end is not None and now >= end:
            _say('duration of %g s reached' % args.duration)
            return EXIT_NODE_ENDED if ended else 0
        stop.wait(0.1)
    _say('stopping on signal')
    return EXIT_NODE_ENDED if ended else 0


def _announce(probe, own, statuses, elapsed_s, late, later, ready_timeout):
    """
    Say "graph up" (or that it is late); return whether it was said.

    Late (past the ready timeout) with a node not up: said at once. With every node up but
    one not yet heard on /diagnostics (its first report, 1 Hz, can come seconds after it
    joined the graph on a loaded machine): waited for up to ``HEARD_WAIT_S`` more.
    """
    every_up = all(s.state == 'up' for s in statuses)
    if every_up and reporting(probe, own, statuses):
        _say('graph up in %.1f s\n%s' % (elapsed_s, status_table(statuses)))
        return True
    if not (late and not every_up) and not later:
        return False
    twice = probe.twice_in_graph([s.name for s in statuses]) if probe else []
    _say('not every node appeared within %g s%s; still running\n%s'
         % (ready_timeout, '; in the ROS graph twice (another node of the name, not ours): '
            + ', '.join(twice) if twice else '', status_table(statuses)))
    return True


if __name__ == '__main__':
    sys.exit(main())
