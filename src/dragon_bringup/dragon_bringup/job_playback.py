"""
The main job's playback: its nodes as child processes, the coil-in played, the planner called.

``run_graph`` brings collision, planner and recorder up first, then kinematics once the recorder
and the collision node subscribe to the poses (so the bag holds the playback from its first
frame), plays coil-in, calls the planner meanwhile, then publishes a path of its own (the
parade loop, ``parade``) on ``path`` as a robot stack would and plays it, brings everything down
(recorder last) and reads the bag back.
"""

import math
from pathlib import Path
import time

from dragon_kinematics.route import Route
from dragon_recorder.bag_reader import read_bag
from dragon_report import animation
from dragon_report.graph_record import GraphRecord
from dragon_ros.graph_names import event_topics, RECORDED
from dragon_ros.params_layers import dump_sections

from .job_client import ClientSession, JobError, START_TIMEOUT_S, wait_until
from .parade import parade_path, parade_points, PARADE_TEXT
from .planner_calls import planner_requests, SERVICES, summarize_answer
from .processes import child_env, ExecutableNotFound, node_argv, node_entry, shared_params_file
from .supervisor import ChildSpec, RestartPolicy, Supervisor

__all__ = ['Children', 'GraphRun', 'JobError', 'run_graph', 'say', 'write_job_params']

# Started first, then PLAYER once they listen; names of processes.NODES.
INFRA = ('collision', 'planner', 'recorder')
PLAYER = ('kinematics',)
# The graph's topics plus every service's calls (introspection CONTENTS in this job).
RECORDED_TOPICS = RECORDED + event_topics()
SERVICE_TIMEOUT_S = 150.0
STOP_TIMEOUT_S = 10.0
MATCH_GRACE_S = 1.5


def summary_animations(animations):
    """Return {file name: 'N frames, X MB, Y s' or the error} for summary.md."""
    return {name: info if isinstance(info, str) else '%d frames, %.2f MB, encoded in %.1f s' % (
        info.frames, info.size_bytes / 1e6, info.seconds) for name, info in animations.items()}


def say(message):
    """Print one progress line of the job, with the UTC time (flushed: pipes see it at once)."""
    print('[main_job %s] %s' % (time.strftime('%H:%M:%S', time.gmtime()), message), flush=True)


def write_job_params(path, config, t_end, bag_path, view_ports=None):
    """
    Write the job's parameter file (node-keyed YAML, given after the shared one).

    Kinematics starts frozen at t = 0 (time_scale 0); ``Client.start_playback`` sets the
    real time scale once the subscribers are matched, the frozen playback goes on from t = 0.

    A node-keyed file, not ``-p``: a later ``--params-file`` with the same keys wins over the
    shared file's ``/**/<node>`` sections however those are ordered (rcl applies sections in
    first-appearance order, so a ``-p`` can lose), and the run folder records what was used.
    view_ports: (Foxglove, page) ports of the viewer, or None without a viewer.
    """
    sections = {
        '/**/kinematics': {'scenario': 'coil_in', 't_start': 0.0, 't_end': float(t_end),
                           'time_scale': 0.0, 'loop': False, 'stop_at_end': True,
                           'service_introspection': 'contents'},
        '/**/planner': {'request_timeout_s': float(SERVICE_TIMEOUT_S),
                        'service_introspection': 'contents'},
        '/**/recorder': {'bag_path': str(bag_path), 'topics': list(RECORDED_TOPICS)},
        # Every node computes for the report's dragon (read-only in the nodes; '/**' wins over
        # the shared file's, which it repeats for the contest's dragon).
        '/**': config.dragon.values(),
    }
    if view_ports:
        sections['/**/viewer'] = {'foxglove_port': int(view_ports[0]),
                                  'page_port': int(view_ports[1])}
    text = ('# Written by dragon_main_job for this run; overrides the shared dragon.yaml.\n'
            + dump_sections(sections))
    Path(path).write_text(text)
    return Path(path)


class Children:
    """
    Graph nodes (by name, see processes.NODES) as child processes, stderr into ``logs/<name>.log``.

    Supervised by ``supervisor.Supervisor`` (own process groups, no orphans if this process dies,
    ordered stop) without restarts: a batch job reports a dead node instead of replaying. Each
    starts as ``processes.node_argv`` builds it, shared parameters file then ``job_params``, in
    ``processes.child_env`` (discovery on loopback unless set, empty counting as unset).
    """

    def __init__(self, names, job_params, logs, user_params=()):
        self._logs = {}
        specs = []
        for name in names:
            entry = node_entry(name)
            try:
                argv = node_argv(entry.package, entry.executable,
                                 params_files=(shared_params_file(),) + tuple(user_params)
                                 + (job_params,))
            except ExecutableNotFound as error:
                raise JobError(str(error)) from None
            specs.append(ChildSpec(name, tuple(argv), env=child_env(),
                                   stop_group=int(name == 'recorder')))
            self._logs[name] = open(Path(logs) / (name + '.log'), 'w', buffering=1)
        self._graph = Supervisor(
            specs, policy=RestartPolicy(max_failures=1), echo=self._write,
            on_event=lambda name, msg: self._write(name, '[main_job] ' + msg))
        self._graph.start()

    def _write(self, name, line):
        log = self._logs.get(name)
        if log is not None and not log.closed:
            log.write(line + '\n')

    def running(self, name):
        """Tell whether child ``name`` is alive."""
        return any(s.name == name and s.pid is not None for s in self._graph.status())

    def pid(self, name):
        """Return the current pid of child ``name`` (None when it is not running)."""
        return next(s.pid for s in self._graph.status() if s.name == name)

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
        codes = self._graph.stop(timeout_s=timeout)
        for log in self._logs.values():
            log.close()
        return codes


def run_graph(run_dir, config, t_end, duration, time_scale, compute, final_pair=(),
              view_ports=None, user_params=()):
    """
    Bring the graph up, play, call the planner, run ``compute()`` meanwhile, bring it down.

    Returns (GraphRecord, compute's value, {service: raw answer or None}). Raises JobError when
    the graph does not come up. The animations (``animation.run_animations``) are drawn from
    the bag, ``final_pair`` (the coil-in limit's benches) red on the last frame. With
    ``view_ports`` (Foxglove, page) the viewer runs too (its addresses are printed while the
    dragon plays; a viewer that cannot start is reported, not fatal). ``user_params``: the
    user's parameters files (``--params``), given to every node after the shared one.
    """
    if time_scale is None:
        time_scale = t_end / duration
    run = GraphRun(run_dir, config, t_end, time_scale, view_ports, user_params)
    answers = None
    try:
        planner_up = run.start_infra()
        run.start_player()
        calls = run.call_planner(planner_up)
        answers = compute()
        run.wait_playback(calls)
        run.play_path()
        run.collect_answers(calls)
    finally:
        run.stop()
    return run.read_back(final_pair), answers, run.raw


class GraphRun:
    """
    The steps of ``run_graph``, in order, and what they leave for the next ones.

    ``services``: {service: what summary.md shows}, ``raw``: {service: answer or None},
    ``playback``: the playback's figures for summary.md.
    """

    def __init__(self, run_dir, config, t_end, time_scale, view_ports, user_params):
        self.run_dir = Path(run_dir)
        self.logs = self.run_dir / 'logs'
        self.logs.mkdir(exist_ok=True)
        self.bag_path = self.run_dir / 'bag'
        self.config, self.t_end, self.time_scale = config, t_end, time_scale
        self.view_ports = view_ports
        self.user_params = tuple(str(Path(f).resolve()) for f in user_params)
        self.job_params = write_job_params(self.run_dir / 'job_params.yaml', config, t_end,
                                           self.bag_path, view_ports)
        self.groups, self.services, self.playback, self.raw = [], {}, {}, {}
        self.route = {}
        self.path = parade_path()   # the path of the job's own, for the planner and kinematics
        self.infra = None
        self.started = None
        self.session = ClientSession(on_viewer=lambda page, fox: say(
            'watch it live: page %s  Foxglove WebSocket %s' % (page, fox)))
        self.client = self.session.node

    def start_infra(self):
        """
        Start collision, planner, recorder (and the viewer); wait until they read the poses.

        Returns whether the planner runs (without it the rest still plays and records; the
        answers say why they are missing). JobError when the others do not come up.
        """
        client = self.client
        self.infra = infra = Children(INFRA + (('viewer',) if self.view_ports else ()),
                                      self.job_params, self.logs, self.user_params)
        self.groups.append(infra)
        say('starting collision, planner, recorder (bag %s)' % self.bag_path)
        wait_until(lambda: {'collision', 'recorder'} <= client.node_names() and (
            'planner' in client.node_names() or not infra.running('planner')), START_TIMEOUT_S)
        if not {'collision', 'recorder'} <= client.node_names():
            raise JobError('nodes did not appear: seen %s; %s' % (
                sorted(client.node_names()), '; '.join(
                    n + ': ' + infra.tail(n) for n in INFRA)))
        planner_up = infra.running('planner')
        if not planner_up:
            say('the planner is not running: %s' % infra.tail('planner', 3))
        if self.view_ports:
            # Heard on /diagnostics once it listens, or gone (a port taken): said either way.
            wait_until(lambda: client.viewer is not None or not infra.running('viewer'),
                       START_TIMEOUT_S)
            if not infra.running('viewer'):
                say('the viewer is not running (the job goes on without it): %s'
                    % infra.tail('viewer', 2))
        # Recorder and collision subscribe to the poses before kinematics publishes a frame.
        if not wait_until(lambda: client.subscribers('handle_poses') >= 2
                          and client.subscribers('dragon_state') >= 3, START_TIMEOUT_S):
            raise JobError('the recorder / collision node never subscribed to the poses')
        return planner_up

    def start_player(self):
        """Start kinematics (frozen at t = 0), then its playback at ``time_scale``."""
        play = Children(PLAYER, self.job_params, self.logs, self.user_params)
        self.groups.insert(0, play)
        say('kinematics plays coil-in t = 0 .. %.6f s at x%.4g (about %.0f s)'
            % (self.t_end, self.time_scale, self.t_end / self.time_scale))
        if not wait_until(lambda: self.client.states_seen > 0, START_TIMEOUT_S):
            raise JobError('kinematics never published: %s' % play.tail('kinematics'))
        # Frozen t = 0 frames flow now; discovery matches the recorder about when it matched us.
        time.sleep(MATCH_GRACE_S)
        self.client.start_playback(self.time_scale)
        self.started = time.monotonic()

    def call_planner(self, planner_up):
        """Send the four planner requests; return {service: (future or None, sent at)}."""
        if planner_up:
            calls = self.client.call_all(planner_requests(self.config, self.path))
        else:
            calls = {name: (None, time.monotonic()) for name in SERVICES}
            self.services = {name: {'error': 'planner not running: '
                                    + self.infra.tail('planner', 1)} for name in SERVICES}
        say('planner services called: %s' % ', '.join(calls))
        return calls

    def wait_playback(self, calls):
        """Wait until the playback reaches t_end (progress every 10 s); fill ``playback``."""
        client, t_end = self.client, self.t_end
        last_report = [0.0]

        def finished():
            now = time.monotonic()
            if now - last_report[0] >= 10.0:
                last_report[0] = now
                say('playback at t = %.2f s of %.2f s; services answered: %d of %d'
                    % (max(client.last_scenario_time, 0.0), t_end,
                       sum(1 for f, _ in calls.values() if f is not None and f.done()),
                       len(calls)))
            return client.last_scenario_time >= t_end - 1e-9
        expected = t_end / self.time_scale
        if not wait_until(finished, expected + START_TIMEOUT_S + 30.0, period=0.2):
            say('playback did not reach t_end (last t = %.3f s)' % client.last_scenario_time)
        wall = (client.last_frame_at or time.monotonic()) - self.started
        self.playback = {'scenario': 'coil_in', 't_end_s': '%.6f' % t_end,
                         'time_scale': '%.4g' % self.time_scale, 'wall_s': '%.1f' % wall,
                         'last_scenario_time_s': '%.6f' % client.last_scenario_time,
                         'dragon_state_frames_seen': client.states_seen}
        say('playback done in %.1f s; waiting for the planner' % wall)

    def play_path(self):
        """Publish the parade loop on ``path``; wait until kinematics has played it to its end."""
        length = Route.from_points(parade_points()).length   # what kinematics will play
        duration = length / self.config.head_speed
        client = self.client
        say('publishing a path of its own on %s/path: %s, %.2f m' % (
            client.get_namespace(), PARADE_TEXT, length))
        started = time.monotonic()
        client.publish_path(self.path)
        played = wait_until(lambda: client.last_scenario_time >= duration - 1e-6,
                            duration / self.time_scale + START_TIMEOUT_S, period=0.2)
        self.route = {'path': PARADE_TEXT, 'length_m': '%.6f' % length,
                      'duration_s': '%.6f' % duration,
                      'kinematics': client.path_status or '(no status heard)',
                      'played_to_s': '%.6f' % max(client.last_scenario_time, 0.0),
                      'wall_s': '%.1f' % (time.monotonic() - started)}
        say('path played to t = %.2f s of %.2f s (%s)' % (
            max(client.last_scenario_time, 0.0), duration, 'done' if played else 'incomplete'))

    def collect_answers(self, calls):
        """Wait for each planner answer (within SERVICE_TIMEOUT_S of its call); keep them."""
        for name, (future, sent) in calls.items():
            if future is not None:
                left = SERVICE_TIMEOUT_S - (time.monotonic() - sent)
                wait_until(future.done, max(left, 0.0), period=0.2)
            if future is None and name in self.services:
                continue
            result = future.result() if future is not None and future.done() else None
            self.raw[name] = result
            self.services[name] = summarize_answer(name, result)
            if future is not None and future.done():
                self.services[name]['seconds'] = '%.1f' % getattr(
                    future, 'seconds', time.monotonic() - sent)
            say('service %s: %s' % (name, self.services[name]))

    def stop(self):
        """Stop every child (kinematics first, the recorder last), then this job's node."""
        say('stopping the graph')
        codes = {}
        for group in self.groups:   # kinematics first; the recorder stops last within its group
            codes.update(group.stop())
        self.session.close()
        self.playback['exit_codes'] = ', '.join('%s %s' % kv for kv in codes.items())
        say('graph down: exit codes %s' % self.playback['exit_codes'])

    def read_back(self, final_pair):
        """Read the bag back, draw the animations from it; return the GraphRecord."""
        counts, errors, contacts, frames, calls = {}, [], {}, {'times': ()}, []
        if (self.bag_path / 'metadata.yaml').exists():
            say('reading the bag back')
            counts, errors, contacts, frames, calls = read_bag(self.bag_path)
        else:
            errors = ['no complete bag at %s' % self.bag_path]
        say('drawing the animations')
        animations = animation.run_animations(
            self.run_dir / 'figures', frames['times'], frames.get('positions'),
            frames.get('touching'), self.config, final_pair, progress=say,
            route=(frames['path'], parade_points()) if 'path' in frames else None)
        if 'path' in frames:
            self.route['frames_recorded'] = len(frames['path']['times'])
            self.route['frames_in_contact'] = frames['path']['frames_in_contact']
        playback = self.playback
        if contacts.get('frames'):
            playback['collision_last_frame'] = 't = %.6f s, min clearance %.3g m' % (
                contacts.get('scenario_time', float('nan')),
                contacts.get('min_clearance', math.nan))
            playback['collision_frames_in_contact'] = contacts['frames_in_contact']
        return GraphRecord(services=self.services, playback=playback, route=self.route,
                           bag_path=str(self.bag_path.relative_to(self.run_dir)),
                           bag_counts=counts, bag_errors=tuple(errors),
                           animations=summary_animations(animations),
                           service_calls=tuple(calls))
