"""
The main job (``dragon_main_job``, what ``make run`` runs): the whole contest in one run folder.

Steps (each prints progress; the LAST line printed names the run folder):
  1. ``runs/<UTC timestamp>/`` is created; the coil-in limit is computed by the pure core (it sets
     the playback window).
  2. The graph comes up under /dragon with the shared parameters file: collision, planner,
     recorder (bag into ``<run>/bag``) and the viewer (its page and Foxglove addresses are
     printed: watch the run live) first, then kinematics once the recorder and the collision
     node subscribe to the poses, so the bag holds the playback from its first frame. Kinematics
     plays coil-in from t = 0 to the coil-in limit with ``time_scale`` = limit / duration.
  3. A client node calls the planner's four services asynchronously (spun in a background
     thread, each with a timeout) while this process computes the report with the pure cores
     (all but the turnaround GA, the costliest step: it runs once, in the planner, and its
     answer fills the report's GA section).
  4. Playback ends (dragon_state reaches t_end); every process is stopped with SIGINT, recorder
     last, so the bag is closed with its metadata.
  5. The bag is read back with rosbags: messages per topic, every message deserialized.
  6. The report (result1/2/4 .xlsx + .csv, figures/ with the animations coil_in.gif and
     turnaround.gif, summary.md with the graph's answers beside the pure cores' and the bag
     counts) is written.
Options: --params FILE and -p NAME:=VALUE (the dragon: every answer, table, figure and the
summary are for it, and every node gets it), --out DIR (default runs/), --duration S (wall
seconds of playback) or --time-scale X,
--t-end S (scenario end; default the coil-in limit), --quick (reduced report), --no-graph
(report only), --view-ports FOXGLOVE PAGE (0 = any free port; without it 8765 8766, or any
free port for one that is taken, said at the start; a viewer that cannot bind the ports given
is said before the playback, and the job goes on without it), --no-view. Exit code 0 when
every step gave its answer, 1 otherwise (the folder is still written; 1 before anything runs
when no run folder can be made in --out), 2 on a bad argument, 130 on SIGINT / SIGTERM (the
graph is brought down first; no report then).
Node overrides go in ``<run>/job_params.yaml``, a second ``--params-file`` with node-keyed
sections (it wins whatever the order of the shared file's sections; the run folder keeps it).
Child output: ``<run>/logs/<node>.log``. Modules: ``job_playback`` (the nodes as processes,
playback, bag), ``job_client`` (this process's node), ``planner_calls`` (requests, answers),
``dragon_recorder.bag_reader``.
"""

import argparse
import math
import signal
import sys
import time

from dragon_report.answers import coil_in_limit_answer, compute_answers, with_ga
from dragon_report.dragon_params import add_dragon_options, dragon_of_args
from dragon_report.report_config import ReportConfig
from dragon_report.run_folder import build_report, new_run_dir
from dragon_ros import domain_id
from dragon_viewer.ports import DEFAULT_PORTS, free_or_any

from .job_playback import JobError, run_graph, say
from .planner_calls import ga_from_plan


def _progress(message):
    print(message, flush=True)   # flushed: a pipe (make, a test) sees progress as it happens


def parse_args(argv):
    parser = argparse.ArgumentParser(prog='dragon_main_job', description=__doc__.split('\n')[1])
    parser.add_argument('--out', default='runs', help='parent folder of the run folder')
    parser.add_argument('--duration', type=float, default=60.0,
                        help='wall seconds the coil-in playback takes (default 60)')
    parser.add_argument('--time-scale', type=float, default=None,
                        help='scenario seconds per wall second (overrides --duration)')
    parser.add_argument('--t-end', type=float, default=None,
                        help='scenario end of the playback (s); default the coil-in limit')
    parser.add_argument('--quick', action='store_true', help='reduced report (tests)')
    parser.add_argument('--no-graph', action='store_true', help='report only, no ROS graph')
    parser.add_argument('--view-ports', type=int, nargs=2, default=None,
                        metavar=('FOXGLOVE', 'PAGE'),
                        help='ports of the viewer (Foxglove WebSocket, page; 0 = any free '
                        'port); default %d %d, any free port for one that is taken'
                        % DEFAULT_PORTS)
    parser.add_argument('--no-view', action='store_true', help='do not start the viewer')
    add_dragon_options(parser, 'a ROS 2 parameters file (the dragon and node settings), given '
                       'to every node and read for the report (repeatable)')
    args = parser.parse_args(argv)
    args.dragon = dragon_of_args(parser, args)
    for name in ('duration', 'time_scale', 't_end'):
        value = getattr(args, name)
        if value is not None and not (math.isfinite(value) and value > 0.0):
            parser.error('--%s must be finite and positive' % name.replace('_', '-'))
    unusable = None if args.no_graph else domain_id.problem()
    if unusable:
        parser.error('cannot start the graph: %s' % unusable)
    args.taken_ports = []
    if args.view_ports is None:   # the defaults, or any free port for one that is taken
        args.view_ports, args.taken_ports = free_or_any(DEFAULT_PORTS)
    if not all(0 <= port <= 65535 for port in args.view_ports):
        parser.error('--view-ports must be two TCP ports in 0 .. 65535 (0 = any free port), '
                     'got %d %d' % tuple(args.view_ports))
    return args


def _interrupt(signum, frame):
    raise KeyboardInterrupt('signal %d' % signum)


def main(argv=None):
    """Run the job; return the exit code (0 every answer present, 1 otherwise, 130 Ctrl-C)."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    # SIGINT and SIGTERM bring the graph down through the finally blocks. SIGINT is set
    # explicitly: a shell starts background jobs with it ignored, which Python would keep.
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)
    config = (ReportConfig.quick(args.dragon) if args.quick
              else ReportConfig(dragon=args.dragon))
    try:
        run_dir = new_run_dir(args.out).resolve()
    except OSError as error:
        print('dragon_main_job: cannot make a run folder in %s: %s'
              % (args.out, error.strerror or error), file=sys.stderr)
        return 1
    say('run folder %s' % run_dir)
    if args.taken_ports and not (args.no_view or args.no_graph):
        say('viewer: port %s taken: the viewer takes any free port in its place (said once '
            'it listens; choose with --view-ports FOXGLOVE PAGE)'
            % ' and '.join(map(str, args.taken_ports)))
    code = 0
    graph, answers = None, None
    try:
        contact, contact_s = None, 0.0
        if not args.no_graph:
            t_end = args.t_end
            if t_end is None:
                say('coil-in limit (pure core) for the playback window')
                started = time.monotonic()
                contact = coil_in_limit_answer(config)
                contact_s = time.monotonic() - started
                t_end = contact.time

            def compute():
                # The GA runs once, in the planner (the costliest step): its answer goes in.
                return compute_answers(config, progress=_progress, contact=contact,
                                       skip=('turnaround_ga',))
            try:
                graph, answers, raw = run_graph(
                    run_dir, config, t_end, args.duration, args.time_scale, compute,
                    final_pair=(contact.bench_a, contact.bench_b) if contact else (),
                    view_ports=None if args.no_view else tuple(args.view_ports),
                    user_params=args.params)
                if contact is not None:
                    answers.seconds['coil_in_limit'] = contact_s
                plan = raw.get('plan_turnaround')
                if plan is not None and plan.success:
                    with_ga(answers, ga_from_plan(plan))
            except JobError as error:
                say('graph failed: %s; writing the report without it' % error)
                code = 1
        if answers is None:
            answers = compute_answers(config, progress=_progress, contact=contact)
        say('writing tables, figures and summary.md')
        build_report(run_dir, config, progress=_progress, graph=graph, answers=answers)
        bad = list(answers.failures)
        if graph is not None:
            bad += ['service ' + k for k, v in graph.services.items() if not v.get('success')]
            bad += ['bag: ' + e for e in graph.bag_errors]
        if bad:
            say('incomplete: %s' % '; '.join(bad))
            code = 1
    except KeyboardInterrupt:
        say('interrupted')
        code = 130
    print('run folder: %s' % run_dir, flush=True)
    return code


if __name__ == '__main__':
    sys.exit(main())
