"""
The main job (``dragon_main_job``, what ``make run`` runs): the whole contest in one run folder.

Steps (each prints progress; the LAST line printed names the run folder):
  1. ``runs/<UTC timestamp>/`` is created; the coil-in limit is computed by the pure core (it sets
     the playback window).
  2. The graph comes up under /dragon with the shared parameters file: collision, planner and
     recorder (bag into ``<run>/bag``) first, then kinematics once the recorder and the collision
     node subscribe to the poses, so the bag holds the playback from its first frame. Kinematics
     plays coil-in from t = 0 to the coil-in limit with ``time_scale`` = limit / duration.
  3. A client node calls the planner's four services asynchronously (spun in a background
     thread, each with a timeout) while this process computes the report with the pure cores
     (all but the turnaround GA, the costliest step: it runs once, in the planner, and its
     answer fills the report's GA section).
  4. Playback ends (dragon_state reaches t_end); every process is stopped with SIGINT, recorder
     last, so the bag is closed with its metadata.
  5. The bag is read back with rosbags: messages per topic, every message deserialized.
  6. The report (result1/2/4 .xlsx + .csv, figures/, summary.md with the graph's answers beside
     the pure cores' and the bag counts) is written.
Options: --out DIR (default runs/), --duration S (wall seconds of playback) or --time-scale X,
--t-end S (scenario end; default the coil-in limit), --quick (reduced report), --no-graph
(report only). Exit code 0 when every step gave its answer, 1 otherwise (the folder is still
written), 130 on SIGINT / SIGTERM (the graph is brought down first; no report then).
Node overrides go in ``<run>/job_params.yaml``, a second ``--params-file`` with node-keyed
sections (it wins whatever the order of the shared file's sections; the run folder keeps it).
Child output: ``<run>/logs/<node>.log``.
"""

import argparse
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import numpy as np

from . import animation, report

NAMESPACE = '/dragon'
GRAPH = (
    # (package, executable, node name)
    ('dragon_collision', 'collision_node', 'collision'),
    ('dragon_planner', 'planner_node', 'planner'),
    ('dragon_bringup', 'recorder_node', 'recorder'),
    ('dragon_kinematics', 'kinematics_node', 'kinematics'),
)
SERVICES = ('coil_in_limit', 'search_pitch', 'plan_turnaround', 'max_head_speed')
# The graph's topics plus every service's calls (introspection CONTENTS in this job).
RECORDED_TOPICS = ('handle_poses', 'dragon_state', 'contacts', 'planner/plan',
                   'kinematics/get_state/_service_event') + tuple(
    'planner/%s/_service_event' % name for name in SERVICES)
START_TIMEOUT_S = 30.0
SERVICE_TIMEOUT_S = 150.0
STOP_TIMEOUT_S = 10.0
MATCH_GRACE_S = 1.5


class JobError(RuntimeError):
    """A step of the main job could not be done (the graph did not come up...)."""


def _progress(message):
    print(message, flush=True)   # flushed: a pipe (make, a test) sees progress as it happens


def _say(message):
    print('[main_job %s] %s' % (time.strftime('%H:%M:%S', time.gmtime()), message), flush=True)


# --- processes ---------------------------------------------------------------------------


def params_file():
    """Return the installed shared parameters file (share/dragon_bringup/config/dragon.yaml)."""
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory('dragon_bringup'), 'config', 'dragon.yaml')


def executable(package, name):
    """Path of an installed executable, as ``ros2 run package name`` finds it."""
    from ament_index_python.packages import get_package_prefix
    path = os.path.join(get_package_prefix(package), 'lib', package, name)
    if not os.access(path, os.X_OK):
        raise JobError('%s is not an executable (run make setup)' % path)
    return path


def write_job_params(path, config, t_end, bag_path):
    """
    Write the job's parameter file (node-keyed YAML, given after the shared one).

    Kinematics starts frozen at t = 0 (time_scale 0); ``Client.start_playback`` sets the
    real time scale once the subscribers are matched, which restarts playback from t = 0.

    A node-keyed file, not ``-p``: a later ``--params-file`` with the same keys wins over the
    shared file's ``/**/<node>`` sections however those are ordered (rcl applies sections in
    first-appearance order, so a ``-p`` can lose), and the run folder records what was used.
    """
    text = '\n'.join([
        '# Written by dragon_main_job for this run; overrides the shared dragon.yaml.',
        '/**/kinematics:', '  ros__parameters:', '    scenario: coil_in',
        '    pitch: %r' % float(config.coil_in_pitch),
        '    head_speed: %r' % float(config.head_speed), '    t_start: 0.0',
        '    t_end: %r' % float(t_end), '    time_scale: 0.0',
        '    loop: false',
        '    service_introspection: contents',
        '/**/planner:', '  ros__parameters:',
        '    request_timeout_s: %r' % float(SERVICE_TIMEOUT_S),
        '    service_introspection: contents',
        '/**/recorder:', '  ros__parameters:', "    bag_path: '%s'" % str(bag_path),
        '    topics: [%s]' % ', '.join(RECORDED_TOPICS), ''])
    Path(path).write_text(text)
    return Path(path)


class Children:
    """
    A group of graph nodes as child processes, stderr into ``logs/<name>.log``.

    Supervised by ``dragon_bringup.graph_process.Graph`` (own process groups, no orphans if this
    process dies, ordered stop) without restarts: a batch job reports a dead node instead of
    replaying. Falls back to plain subprocesses when that module is not installed.
    """

    def __init__(self, nodes, job_params, logs):
        self._logs = {}
        self._procs = {}
        self._graph = None
        argv = {}
        for package, exe, name in nodes:
            argv[name] = [executable(package, exe), '--ros-args', '-r', '__ns:=' + NAMESPACE,
                          '--params-file', params_file(), '--params-file', str(job_params)]
            self._logs[name] = open(Path(logs) / (name + '.log'), 'w', buffering=1)
        env = dict(os.environ)
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        env.setdefault('PYTHONUNBUFFERED', '1')
        try:
            from .graph_process import ChildSpec, Graph, RestartPolicy
        except ImportError:
            for name, args in argv.items():
                self._procs[name] = subprocess.Popen(
                    args, stdout=self._logs[name], stderr=subprocess.STDOUT,
                    stdin=subprocess.DEVNULL, env=env)
            return
        specs = [ChildSpec(name, tuple(args), env=env, stop_group=int(name == 'recorder'))
                 for name, args in argv.items()]
        self._graph = Graph(specs, policy=RestartPolicy(max_failures=1),
                            on_event=lambda name, msg: self._write(name, '[main_job] ' + msg),
                            echo=self._write)
        self._graph.start()

    def _write(self, name, line):
        log = self._logs.get(name)
        if log is not None and not log.closed:
            log.write(line + '\n')

    def running(self, name):
        """Tell whether child ``name`` is alive."""
        if self._graph is None:
            return self._procs[name].poll() is None
        return any(s.name == name and s.pid is not None for s in self._graph.status())

    def tail(self, name, lines=5):
        """Return the last lines ``name`` printed, joined with ' | '."""
        try:
            text = Path(self._logs[name].name).read_text()
        except OSError:
            return ''
        own = [ln for ln in text.strip().splitlines() if not ln.startswith('[main_job]')]
        return ' | '.join(own[-lines:])

    def stop(self, timeout=STOP_TIMEOUT_S):
        """SIGINT every child (recorder last), escalate if needed; return {name: exit code}."""
        if self._graph is not None:
            codes = self._graph.stop(timeout_s=timeout)
        else:
            codes = {}
            for name in sorted(self._procs, key=lambda n: n == 'recorder'):
                proc = self._procs[name]
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)
                    try:
                        proc.wait(timeout)
                    except subprocess.TimeoutExpired:
                        proc.kill()
                        proc.wait()
                codes[name] = proc.returncode
        for log in self._logs.values():
            log.close()
        return codes


# --- the client node ---------------------------------------------------------------------


def summarize_answer(name, answer):
    """Return the fields of a planner answer worth showing in summary.md (plain values)."""
    if answer is None:
        return {'error': 'no answer within the timeout'}
    out = {'success': bool(answer.success)}
    if answer.message:
        out['message'] = answer.message[:200]
    if name == 'coil_in_limit':
        out.update(time=answer.time, bench_a=answer.bench_a, bench_b=answer.bench_b)
    elif name == 'search_pitch':
        out.update(pitch=answer.pitch, iterations=answer.iterations,
                   evaluations=answer.evaluations)
    elif name == 'plan_turnaround':
        out.update(total_length=answer.total_length, collision_free=answer.collision_free,
                   radii=', '.join('%.6f' % a.radius for a in answer.arcs),
                   generations=len(answer.best_fitness))
    elif name == 'max_head_speed':
        out.update(head_speed=answer.head_speed, handle_index=answer.handle_index,
                   time=answer.time)
    return out


def ga_from_plan(answer):
    """
    Return the planner's PlanTurnaround answer as the report's GA dict (see report.with_ga).

    The entry radius is |start of arc 1| (the head leaves the coil-in spiral there).
    """
    ga = {'source': 'planner service', 'total_length': float(answer.total_length),
          'collision_free': bool(answer.collision_free),
          'best_history': tuple(float(v) for v in answer.best_fitness), 'mean_history': None}
    if len(answer.arcs) >= 2:
        a1, a2 = answer.arcs[0], answer.arcs[1]
        ga['entry_radius'] = math.hypot(a1.center.x + a1.radius * math.cos(a1.start_angle),
                                        a1.center.y + a1.radius * math.sin(a1.start_angle))
        ga['radius_ratio'] = a1.radius / a2.radius
        ga['R1'], ga['R2'] = float(a1.radius), float(a2.radius)
    return ga


class Client:
    """A node of this process that calls the planner and watches the playback."""

    def __init__(self):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        self._rclpy = rclpy
        self.context = rclpy.Context()
        # Python keeps SIGINT (KeyboardInterrupt in the main thread): rclpy's handler would only
        # shut this context down and leave the job waiting.
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('main_job', namespace=NAMESPACE, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.last_scenario_time = -math.inf
        self.states_seen = 0
        self.last_frame_at = None
        from dragon_msgs.msg import DragonState
        self._sub = self.node.create_subscription(
            DragonState, 'dragon_state', self._on_state,
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE), raw=True)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: B902 - shutdown of the context ends the spin
            pass

    def _on_state(self, data):
        from dragon_ros.cdr import decode_state_time
        try:
            self.last_scenario_time = decode_state_time(data)[2]
            self.states_seen += 1
            self.last_frame_at = time.monotonic()
        except ValueError:
            pass

    def start_playback(self, time_scale):
        """Set kinematics' time_scale (restarts playback at t_start); JobError if refused."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        client = self.node.create_client(SetParameters, 'kinematics/set_parameters')
        if not client.wait_for_service(timeout_sec=START_TIMEOUT_S):
            raise JobError('kinematics/set_parameters never appeared')
        request = SetParameters.Request(
            parameters=[Parameter('time_scale', value=float(time_scale)).to_parameter_msg()])
        future = client.call_async(request)
        if not _wait(future.done, START_TIMEOUT_S, period=0.02) or future.result() is None:
            raise JobError('kinematics did not answer set_parameters')
        result = future.result().results[0]
        if not result.successful:
            raise JobError('kinematics refused time_scale %g: %s' % (time_scale, result.reason))
        self.last_scenario_time = -math.inf

    def node_names(self):
        return {name for name, ns in self.node.get_node_names_and_namespaces()
                if ns == NAMESPACE}

    def subscribers(self, topic):
        return self.node.count_subscribers(NAMESPACE + '/' + topic)

    def call_all(self, requests):
        """Send every (name, type, request) asynchronously; return name -> (future, sent at)."""
        calls = {}
        for name, srv_type, request in requests:
            client = self.node.create_client(srv_type, 'planner/' + name)
            if not client.wait_for_service(timeout_sec=START_TIMEOUT_S):
                calls[name] = (None, time.monotonic())
                continue
            sent = time.monotonic()
            future = client.call_async(request)
            future.add_done_callback(
                lambda f, sent=sent: setattr(f, 'seconds', time.monotonic() - sent))
            calls[name] = (future, sent)
        return calls

    def close(self):
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=2.0)


def planner_requests(config):
    """Return the four planner requests for ``config`` (the pure cores' settings)."""
    from dragon_msgs.srv import CoilInLimit, MaxHeadSpeed, PlanTurnaround, SearchPitch
    coil = CoilInLimit.Request(pitch=config.coil_in_pitch, head_speed=config.head_speed)
    pitch = SearchPitch.Request(pitch_min=config.pitch_bracket[0],
                                pitch_max=config.pitch_bracket[1],
                                tolerance=config.pitch_tolerance,
                                turnaround_radius=config.turnaround_radius,
                                method=config.pitch_methods[0])
    plan = PlanTurnaround.Request(pitch=config.turnaround_pitch,
                                  turnaround_radius=config.turnaround_radius,
                                  radius_ratio=config.radius_ratio,
                                  population=config.ga_population,
                                  generations=config.ga_generations, seed=config.ga_seed)
    speed = MaxHeadSpeed.Request(pitch=config.turnaround_pitch,
                                 turnaround_radius=config.turnaround_radius,
                                 speed_limit=config.speed_limit, t_start=-100.0, t_end=100.0)
    return [('coil_in_limit', CoilInLimit, coil), ('search_pitch', SearchPitch, pitch),
            ('plan_turnaround', PlanTurnaround, plan), ('max_head_speed', MaxHeadSpeed, speed)]


# --- the bag -----------------------------------------------------------------------------


def read_bag(path):
    """
    Read a bag back with rosbags, deserializing every message with the bag's own definitions.

    Returns (counts: topic -> (msgtype, messages), errors: list of str, contacts: dict with the
    collision node's last frame: scenario_time, min_clearance, frames_in_contact, frames: dict
    of the animation's arrays: times (T,) s, positions (T, H, 2) m of the DragonState messages,
    touching: per state the benches of the ContactArray of the same scenario time; calls: the
    service calls the graph answered, as dicts for the report, in the order of their answers).
    """
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_typestore, Stores
    from .service_events import deserialize, read_service_calls, types_from_msgdef
    typestore = get_typestore(Stores.ROS2_JAZZY)
    counts, errors = {}, []
    contacts = {'frames': 0, 'frames_in_contact': 0}
    states, pairs = [], {}
    with Reader(path) as reader:
        types = {}
        for conn in reader.connections:
            if conn.msgtype not in typestore.types and conn.msgdef.data:
                types.update(types_from_msgdef(conn.msgdef.data, conn.msgtype))
        if types:
            typestore.register(types)
        for conn in reader.connections:
            counts[conn.topic] = [conn.msgtype, 0]
        for conn, _, raw in reader.messages():
            counts[conn.topic][1] += 1
            try:
                msg = deserialize(typestore, raw, conn.msgtype)
            except Exception as error:  # noqa: B902 - every failure is reported, not raised
                errors.append('%s: %s: %s' % (conn.topic, type(error).__name__, error))
                continue
            if conn.msgtype == 'dragon_msgs/msg/ContactArray':
                contacts['frames'] += 1
                contacts['frames_in_contact'] += int(len(msg.contacts) > 0)
                contacts['scenario_time'] = float(msg.scenario_time)
                contacts['min_clearance'] = float(msg.min_clearance)
                pairs[float(msg.scenario_time)] = {k for c in msg.contacts
                                                   for k in (c.bench_a, c.bench_b)}
            elif conn.msgtype == 'dragon_msgs/msg/DragonState':
                states.append((float(msg.scenario_time), [(p.position.x, p.position.y)
                                                          for p in msg.handles]))
        total = sum(c[1] for c in counts.values())
        if total != reader.message_count:
            errors.append('read %d messages, metadata says %d' % (total, reader.message_count))
    frames = {'times': np.array([t for t, _ in states]),
              'positions': np.array([p for _, p in states]).reshape(len(states), -1, 2),
              'touching': [pairs.get(t, set()) for t, _ in states]}
    try:
        calls = [call_row(call) for call in read_service_calls(path)]
    except Exception as error:  # noqa: B902 - reported, not raised
        calls = []
        errors.append('service events: %s: %s' % (type(error).__name__, error))
    return {k: tuple(v) for k, v in counts.items()}, errors, contacts, frames, calls


def call_row(call):
    """One ServiceCall as the report shows it (plain values; times from the event stamps)."""
    response = call.response
    return {'service': call.service, 'request_ns': call.request_ns,
            'duration_s': call.duration_s,
            'success': None if response is None else bool(response.success),
            'message': '' if response is None else str(response.message)[:120]}


def summary_animations(animations):
    """Return {file name: 'N frames, X MB, Y s' or the error} for summary.md."""
    return {name: info if isinstance(info, str) else '%d frames, %.2f MB, encoded in %.1f s' % (
        info.frames, info.size_bytes / 1e6, info.seconds) for name, info in animations.items()}


# --- the job -----------------------------------------------------------------------------


def _wait(predicate, timeout, period=0.1):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return predicate()


def run_graph(run_dir, config, t_end, duration, time_scale, compute, final_pair=()):
    """
    Bring the graph up, play, call the planner, run ``compute()`` meanwhile, bring it down.

    Returns (GraphRecord, compute's value, {service: raw answer or None}). Raises JobError when
    the graph does not come up. The animations (``animation.run_animations``) are drawn from
    the bag, ``final_pair`` (the coil-in limit's benches) red on the last frame.
    """
    logs = Path(run_dir) / 'logs'
    logs.mkdir(exist_ok=True)
    bag_path = Path(run_dir) / 'bag'
    if time_scale is None:
        time_scale = t_end / duration
    job_params = write_job_params(Path(run_dir) / 'job_params.yaml', config, t_end, bag_path)
    groups, services, playback, raw = [], {}, {}, {}
    client = Client()
    answers = None
    try:
        infra = Children(GRAPH[:-1], job_params, logs)
        groups.append(infra)
        _say('starting collision, planner, recorder (bag %s)' % bag_path)
        _wait(lambda: {'collision', 'recorder'} <= client.node_names() and (
            'planner' in client.node_names() or not infra.running('planner')), START_TIMEOUT_S)
        if not {'collision', 'recorder'} <= client.node_names():
            raise JobError('nodes did not appear: seen %s; %s' % (
                sorted(client.node_names()), '; '.join(
                    n + ': ' + infra.tail(n) for _, _, n in GRAPH[:-1])))
        planner_up = infra.running('planner')
        if not planner_up:
            # The rest of the graph still plays and records; the answers say why they are missing.
            _say('the planner is not running: %s' % infra.tail('planner', 3))
        # Recorder and collision subscribe to the poses before kinematics publishes a frame.
        if not _wait(lambda: client.subscribers('handle_poses') >= 2
                     and client.subscribers('dragon_state') >= 3, START_TIMEOUT_S):
            raise JobError('the recorder / collision node never subscribed to the poses')
        play = Children(GRAPH[-1:], job_params, logs)
        groups.insert(0, play)
        _say('kinematics plays coil-in t = 0 .. %.6f s at x%.4g (about %.0f s)'
             % (t_end, time_scale, t_end / time_scale))
        if not _wait(lambda: client.states_seen > 0, START_TIMEOUT_S):
            raise JobError('kinematics never published: %s' % play.tail('kinematics'))
        # Frozen t = 0 frames flow now; discovery matches the recorder about when it matched us.
        time.sleep(MATCH_GRACE_S)
        client.start_playback(time_scale)
        started = time.monotonic()
        if planner_up:
            calls = client.call_all(planner_requests(config))
        else:
            calls = {name: (None, time.monotonic()) for name in SERVICES}
            services = {name: {'error': 'planner not running: ' + infra.tail('planner', 1)}
                        for name in SERVICES}
        _say('planner services called: %s' % ', '.join(calls))
        answers = compute()
        expected = t_end / time_scale
        last_report = [0.0]

        def finished():
            now = time.monotonic()
            if now - last_report[0] >= 10.0:
                last_report[0] = now
                _say('playback at t = %.2f s of %.2f s; services answered: %d of %d'
                     % (max(client.last_scenario_time, 0.0), t_end,
                        sum(1 for f, _ in calls.values() if f is not None and f.done()),
                        len(calls)))
            return client.last_scenario_time >= t_end - 1e-9
        if not _wait(finished, expected + START_TIMEOUT_S + 30.0, period=0.2):
            _say('playback did not reach t_end (last t = %.3f s)' % client.last_scenario_time)
        wall = (client.last_frame_at or time.monotonic()) - started
        playback = {'scenario': 'coil_in', 't_end_s': '%.6f' % t_end,
                    'time_scale': '%.4g' % time_scale, 'wall_s': '%.1f' % wall,
                    'last_scenario_time_s': '%.6f' % client.last_scenario_time,
                    'dragon_state_frames_seen': client.states_seen}
        _say('playback done in %.1f s; waiting for the planner' % wall)
        for name, (future, sent) in calls.items():
            if future is not None:
                left = SERVICE_TIMEOUT_S - (time.monotonic() - sent)
                _wait(future.done, max(left, 0.0), period=0.2)
            if future is None and name in services:
                continue
            result = future.result() if future is not None and future.done() else None
            raw[name] = result
            services[name] = summarize_answer(name, result)
            if future is not None and future.done():
                services[name]['seconds'] = '%.1f' % getattr(
                    future, 'seconds', time.monotonic() - sent)
            _say('service %s: %s' % (name, services[name]))
    finally:
        _say('stopping the graph')
        codes = {}
        for group in groups:   # kinematics first; the recorder stops last within its group
            codes.update(group.stop())
        client.close()
        playback['exit_codes'] = ', '.join('%s %s' % kv for kv in codes.items())
        _say('graph down: exit codes %s' % playback['exit_codes'])
    counts, errors, contacts, frames, calls = {}, [], {}, {'times': ()}, []
    if (bag_path / 'metadata.yaml').exists():
        _say('reading the bag back')
        counts, errors, contacts, frames, calls = read_bag(bag_path)
    else:
        errors = ['no complete bag at %s' % bag_path]
    _say('drawing the animations')
    animations = animation.run_animations(
        Path(run_dir) / 'figures', frames['times'], frames.get('positions'),
        frames.get('touching'), config, final_pair, progress=_say)
    if contacts.get('frames'):
        playback['collision_last_frame'] = 't = %.6f s, min clearance %.3g m' % (
            contacts.get('scenario_time', float('nan')), contacts.get('min_clearance', math.nan))
        playback['collision_frames_in_contact'] = contacts['frames_in_contact']
    record = report.GraphRecord(services=services, playback=playback,
                                bag_path=str(bag_path.relative_to(run_dir)),
                                bag_counts=counts, bag_errors=tuple(errors),
                                animations=summary_animations(animations),
                                service_calls=tuple(calls))
    return record, answers, raw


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
    args = parser.parse_args(argv)
    for name in ('duration', 'time_scale', 't_end'):
        value = getattr(args, name)
        if value is not None and not (math.isfinite(value) and value > 0.0):
            parser.error('--%s must be finite and positive' % name.replace('_', '-'))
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
    config = report.ReportConfig.quick() if args.quick else report.ReportConfig()
    run_dir = report.new_run_dir(args.out).resolve()
    _say('run folder %s' % run_dir)
    code = 0
    graph, answers = None, None
    try:
        contact, contact_s = None, 0.0
        if not args.no_graph:
            t_end = args.t_end
            if t_end is None:
                _say('coil-in limit (pure core) for the playback window')
                started = time.monotonic()
                contact = report.coil_in_limit_answer(config)
                contact_s = time.monotonic() - started
                t_end = contact.time

            def compute():
                # The GA runs once, in the planner (the costliest step): its answer goes in.
                return report.compute_answers(config, progress=_progress, contact=contact,
                                              skip=('turnaround_ga',))
            try:
                graph, answers, raw = run_graph(
                    run_dir, config, t_end, args.duration, args.time_scale, compute,
                    final_pair=(contact.bench_a, contact.bench_b) if contact else ())
                if contact is not None:
                    answers.seconds['coil_in_limit'] = contact_s
                plan = raw.get('plan_turnaround')
                if plan is not None and plan.success:
                    report.with_ga(answers, ga_from_plan(plan))
            except JobError as error:
                _say('graph failed: %s; writing the report without it' % error)
                code = 1
        if answers is None:
            answers = report.compute_answers(config, progress=_progress, contact=contact)
        _say('writing tables, figures and summary.md')
        report.build_report(run_dir, config, progress=_progress, graph=graph, answers=answers)
        bad = list(answers.failures)
        if graph is not None:
            bad += ['service ' + k for k, v in graph.services.items() if not v.get('success')]
            bad += ['bag: ' + e for e in graph.bag_errors]
        if bad:
            _say('incomplete: %s' % '; '.join(bad))
            code = 1
    except KeyboardInterrupt:
        _say('interrupted')
        code = 130
    print('run folder: %s' % run_dir, flush=True)
    return code


if __name__ == '__main__':
    sys.exit(main())
