"""
The kinematics node: plays a scenario and publishes the dragon's handles at a fixed rate.

Publishes (relative names, so ``-r __ns:=/dragon`` moves them):
  handle_poses  geometry_msgs/PoseArray   224 handle centres; orientation = yaw of the bench that
                                          starts at the handle (the last handle takes the tail's)
  dragon_state  dragon_msgs/DragonState   the same with velocities, speeds and path segments
  ~/markers     visualization_msgs/MarkerArray  one CUBE per bench (<= 10 Hz, while subscribed)
  ~/route       nav_msgs/Path             each path it plays, stamped at its start
  /clock        rosgraph_msgs/Clock       with publish_clock: the scenario seconds played
  /diagnostics  diagnostic_msgs/DiagnosticArray  1 Hz: the rate (WARN below 90 %), the path
Subscribes:
  path          nav_msgs/Path             a path of the client's own to play (``path_messages``)
Serves:
  ~/get_state        dragon_msgs/GetState       full states of a scenario at up to 20 times
  ~/get_state_table  dragon_msgs/GetStateTable  flat handle-major tables at up to 301 times
  ~/set_path         dragon_msgs/SetPath        the same as ``path``, with a head speed

Scenario time runs at ``time_scale`` scenario seconds per second of the node clock (/clock with
use_sim_time; with publish_clock a steady clock of its own) from t_start to t_end, then loops or
holds the final pose at the rate (stop_at_end: stops). A new time_scale (0: paused, the pose
held) continues where the playback is; other playback parameters restart it from t_start. An
accepted path sets scenario 'path' and the window 0..0 (the path from its first to last point).
"""

import threading

from dragon_msgs.msg import DragonState
from dragon_msgs.srv import GetState, GetStateTable
from dragon_ros import qos_overrides
from dragon_ros.cdr import encode_dragon_state, encode_pose_array
from dragon_ros.diagnostics import HARDWARE_ID, rate_status, RateMeter, Updater
from dragon_ros.discovery_hold import DiscoveryHold, WAIT_MAX_S
from dragon_ros.graph_names import FRAME_ID
from dragon_ros.introspection import introspect
from dragon_ros.node_runner import FinishesWork, run
from dragon_ros.parameters import declare_dragon, ParameterTable, Setting
from dragon_ros.parameters import warn_unknown_overrides
from dragon_ros.publishing import publish, wait_acked
from dragon_ros.rclpy_private import QueuedOnceExecutor
from dragon_ros.sim_clock import PlaybackClock
from dragon_ros.state_messages import bench_markers, handle_yaw, state_table, state_to_msg
from geometry_msgs.msg import PoseArray
import numpy as np
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from visualization_msgs.msg import MarkerArray

from .chain import ChainError
from .dragon import Dragon
from .inputs import check_frame_id, check_frame_ids, DRAGON, FRAME_ID_MAX, SCENARIO_TIME
from .path_messages import PathInput
from .playback import build_scenario, DEFAULT_WINDOW, PATH, Playback, request_scenario
from .playback import scenario_window

NAME = 'kinematics'
# A DragonState is 224 Pose objects: ~4 ms to build, ~2 ms to serialize and ~5 ms for a Python
# client to rebuild here, 3-5x that on a slow machine; 20 of them stay well within 1 s end to end.
MAX_TIMES_PER_REQUEST = 20
# A table is flat float64 arrays, ~11 kB per time; the transport bounds it (1000 times took 2.2 s
# here): 301 times, the longest contest table (coil-in 0 .. 300 s), cross in a few 100 ms.
MAX_TABLE_TIMES = 301
MARKER_PERIOD_S = 0.1
PATH_BUDGET_S = 1.5    # a client's wait (the stream never waits): a 200-corner zigzag fits

# The publishers' QoS are the graph's (dragon_ros.graph_names: why each is what it is).
POSE_QOS = qos_overrides.publisher_profile('handle_poses')
MARKER_QOS = qos_overrides.publisher_profile('kinematics/markers')

# The live parameters apply as set; a change of another restarts playback (time_scale goes on).
PARAMETERS = ParameterTable(
    Setting('scenario', 'coil_in', "Scenario to play: 'coil_in', 'turnaround' or 'path' (the "
            'last path received on path or ~/set_path)', live=False),
    Setting('publish_rate_hz', 10.0, 'Publishing rate (Hz)', 0.1, 2000.0, live=False),
    Setting('time_scale', 1.0, 'Scenario seconds per second of the node clock', 0.0, 1000.0),
    Setting('t_start', 0.0, 'Scenario time to start at (s), in %s; t_start = t_end = 0: default '
            'window (coil_in %g..%g, turnaround %g..%g)'
            % ((SCENARIO_TIME.range_text(),) + DEFAULT_WINDOW['coil_in']
               + DEFAULT_WINDOW['turnaround']),
            SCENARIO_TIME.low, SCENARIO_TIME.high, live=False),
    Setting('t_end', 0.0, 'Scenario time to stop at (s), in %s' % SCENARIO_TIME.range_text(),
            SCENARIO_TIME.low, SCENARIO_TIME.high, live=False),
    Setting('loop', False, 'Start again at t_start after t_end'),
    Setting('stop_at_end', False, 'Stop publishing at t_end (else the final pose is held at the '
            'rate, standing: velocities and speeds 0)'),
    Setting('frame_id', FRAME_ID, 'Frame of all published poses and of the paths taken (1 to '
            "%d letters, digits or '_./-')" % FRAME_ID_MAX, valid=check_frame_id),
    Setting('same_frames', [], 'Frames a path may come in that you declare the same as '
            "frame_id (taken as they are, no transform), e.g. ['map']", valid=check_frame_ids),
    Setting('path_budget_s', PATH_BUDGET_S, 'Seconds a path on path or ~/set_path may take to '
            'check: estimated first (refused at once if over), stopped at this bound', 0.05,
            60.0),
    Setting('discovery_hold_s', 2.0, 'Seconds between start-up and the first frame, so that '
            'running subscribers match first', 0.0, 60.0, read_only=True),
    Setting('min_subscribers', 0, 'Hold the first frame until this many pose subscribers have '
            'matched (at most %g s)' % WAIT_MAX_S, 0, 1000, read_only=True),
    Setting('wait_for_readers', [], 'Node names (relative or absolute) whose pose subscriptions '
            "must match before the first frame (at most %g s), e.g. ['collision', 'recorder']"
            % WAIT_MAX_S, read_only=True),
    Setting('publish_clock', False, 'Publish /clock = scenario seconds played (then this node '
            'plays on its own steady clock and refuses use_sim_time)', read_only=True))


class KinematicsNode(Node, FinishesWork):
    """Adapter between the kinematics core and ROS: parameters, timer, publishers, service."""

    def __init__(self, **kwargs):
        super().__init__(NAME, **kwargs)
        self._lock = threading.Lock()           # the scenario played: timer, services, sets
        self._playback_lock = threading.Lock()  # the playback: timer and parameter sets
        # The dragon (benches, pitches, head speed...) is the graph's: read-only, one for all.
        self._dragon = declare_dragon(self, DRAGON, Dragon)
        self._route = None  # the RouteScenario of the last accepted path
        self._params = PARAMETERS.declare(self)
        self._time = PlaybackClock(self, self._params.publish_clock)
        self._start_scenario()
        # Hot topics: the user may override their QoS (a bad override stops the start).
        self._pose_pub = qos_overrides.publisher(self, PoseArray, 'handle_poses', POSE_QOS)
        self._state_pub = qos_overrides.publisher(self, DragonState, 'dragon_state', POSE_QOS)
        self._marker_pub = qos_overrides.publisher(self, MarkerArray, '~/markers', MARKER_QOS)
        self._create_services()
        warn_unknown_overrides(self)
        PARAMETERS.watch(self, self._params, self._candidate, self._apply)
        # Frames on a group of their own: at a high rate the timer is always ready, and in the
        # default group it would keep the parameter services waiting behind it.
        self._timer_group = MutuallyExclusiveCallbackGroup()
        self._timer = self._playback = self._timer_period_s = None
        self._frames = RateMeter()
        self._add_diagnostics()
        # Subscribers that are already running (recorder, collision) need a moment to discover a
        # new (or restarted) publisher; frames published before they match are lost to them.
        self._restart_playback(hold=self._params.discovery_hold_s > 0.0)
        name, window, scenario = self._playing
        self.get_logger().info(
            "playing '%s' (pitch %.4g m, head speed %.4g m/s) t = %g .. %g s at %g Hz, x%g"
            % (name, scenario.pitch, scenario.head_speed, window[0], window[1],
               self._params.publish_rate_hz, self._params.time_scale))

    def _start_scenario(self):
        """Play the scenario the parameters give, or the default coil-in if they are refused."""
        try:
            self._commit(self._candidate(self._params))
        except ValueError as error:
            self.get_logger().error('refused the scenario parameters at start: %s; playing the '
                                    'default coil_in scenario' % error)
            vars(self._params).update(scenario='coil_in', t_start=0.0, t_end=0.0)
            self._commit(self._candidate(self._params))
            self.set_parameters([Parameter('scenario', value='coil_in'),
                                 Parameter('t_start', value=0.0), Parameter('t_end', value=0.0)])

    def _create_services(self):
        self._service_group = MutuallyExclusiveCallbackGroup()
        self._get_state_srv = self.create_service(
            GetState, '~/get_state', self._on_get_state, callback_group=self._service_group,
            qos_profile=qos_overrides.service_profile())
        self._table_srv = self.create_service(
            GetStateTable, '~/get_state_table', self._on_get_state_table,
            callback_group=self._service_group, qos_profile=qos_overrides.service_profile())
        self._path_input = PathInput(self, self._dragon, self._play_route, self._path_limits)
        introspect(self, [self._get_state_srv, self._table_srv, self._path_input.service])

    def _add_diagnostics(self):
        self._diagnostics = Updater(self, HARDWARE_ID)
        self._diagnostics.add('playback', lambda: rate_status(
            self._params.publish_rate_hz, self._frames.rate_hz(), self._frames.count,
            self._pose_pub.get_subscription_count(),
            'holding' if self._hold else self._stop_state if self._stopped
            else 'holding the final pose' if self._stop_state == 'holding the final pose'
            else 'paused' if self._params.time_scale == 0.0 else 'playing'))
        self._diagnostics.add('path', self._path_input.status)

    # --- playback -------------------------------------------------------------------------

    def _restart_playback(self, hold=False):
        """Play from t_start; with ``hold`` only once discovery has settled (``_holding``)."""
        period_s = 1.0 / self._params.publish_rate_hz
        with self._playback_lock:
            # The same rate keeps its timer: a new one would first fire a period later, and a
            # client sending a path every 50 ms would cost the stream a frame each time.
            if self._timer is not None and self._timer_period_s != period_s:
                self.destroy_timer(self._timer)
                self._timer = None
            if self._playback is None:
                self._playback = Playback(self._playing[1], self._params.time_scale,
                                          self._params.loop, self._time.now_s(), held=hold)
            else:
                self._playback.restart(self._playing[1], self._time.now_s(), held=hold)
            self._hold = DiscoveryHold(
                self, self._pose_pub, self._params.discovery_hold_s,
                self._params.min_subscribers, self._params.wait_for_readers) if hold else None
            self._stopped = False
            self._stop_state = 'finished'
            self._last_marker = None
            if self._timer is None:
                self._timer_period_s = period_s
                self._timer = self.create_timer(period_s, self._on_timer,
                                                callback_group=self._timer_group,
                                                clock=self._time.clock)

    def scenario_time(self):
        """Scenario time (s) now, and whether playback has passed t_end."""
        return self._playback.at(self._time.now_s())[:2]

    def _holding(self):
        """Whether the first frames are still held back for discovery (``DiscoveryHold``)."""
        if self._hold is None:
            return False
        if self._hold.holding():
            return True
        if self._hold.warning:
            self.get_logger().warning('playback %s' % self._hold.warning)
        self._hold = None
        self._playback.release(self._time.now_s())
        return False

    def _on_timer(self):
        with self._playback_lock:
            self._frame()

    def _frame(self):
        holding = not self._stopped and self._holding()
        t, finished, played = self._playback.at(self._time.now_s())
        self._time.tick(played)  # /clock, when this node is the graph's clock
        if self._stopped or holding:
            return
        with self._lock:
            scenario, geometry = self._playing[2], self._dragon.geometry
        try:
            state = scenario.state(np.array([t]))
        except ChainError as error:
            self._stop('cannot place the chain at t = %.6f s: %s; publishing stopped, node stays '
                       'up (change parameters to continue)' % (t, error), error=True)
            return
        if finished or self._params.time_scale == 0.0:  # the rate holds; the dragon stands
            state.velocities[...] = 0.0
            state.speeds[...] = 0.0
        self._publish(state, t, geometry, self._time.stamp(played))
        if finished and self._params.stop_at_end:
            self._stop('reached t_end = %g s; publishing stopped (set loop:=true to repeat)' % t)
        elif finished and self._stop_state != 'holding the final pose':
            self._stop_state = 'holding the final pose'
            self.get_logger().info('reached t_end = %g s; holding the final pose at %g Hz (set '
                                   'loop:=true to repeat, stop_at_end:=true to stop publishing)'
                                   % (t, self._params.publish_rate_hz))

    def _stop(self, why, error=False):
        self._stopped = True
        self._stop_state = why if error else 'finished'
        # Two call sites: rclpy refuses a second severity from one call site (ValueError).
        if error:
            self.get_logger().error(why)
        else:
            self.get_logger().info(why)

    def _publish(self, state, t, geometry, stamp):
        positions, frame_id = state.positions[:, 0, :], self._params.frame_id
        yaw = handle_yaw(positions)
        # The state goes first so that a subscriber of both has the scenario time of a frame
        # before its poses.
        publish(self, self._state_pub, encode_dragon_state(
            stamp.sec, stamp.nanosec, frame_id, t, positions, yaw,
            state.velocities[:, 0, :], state.speeds[:, 0], state.segments[:, 0]))
        publish(self, self._pose_pub, encode_pose_array(
            stamp.sec, stamp.nanosec, frame_id, positions, yaw))
        self._frames.tick()
        if self._marker_pub.get_subscription_count() == 0:
            return  # nobody looks: no marker work at all
        now = self.get_clock().now()
        if (self._last_marker is None
                or (now - self._last_marker).nanoseconds * 1e-9 >= MARKER_PERIOD_S):
            self._last_marker = now
            publish(self, self._marker_pub, bench_markers(
                positions, geometry, frame_id, stamp.sec, stamp.nanosec))

    # --- parameters -----------------------------------------------------------------------

    def _candidate(self, proposed):
        """Return (name, window, scenario) the ``proposed`` values give; ValueError if refused."""
        window = scenario_window(proposed.scenario, proposed.t_start, proposed.t_end,
                                 self._route)
        scenario = build_scenario(proposed.scenario, self._dragon, self._route)
        scenario.state(np.array([window[0]]))  # the chain must be placeable at the start
        return proposed.scenario, window, scenario

    def _commit(self, playing):
        """Make (name, window, scenario) from ``_candidate`` what the node plays."""
        with self._lock:
            self._playing = playing

    def _path_limits(self):
        """Return (frame_id, budget seconds, same frames) a path is taken in (``PathInput``)."""
        return self._params.frame_id, self._params.path_budget_s, tuple(self._params.same_frames)

    def _play_route(self, route):
        """Play ``route`` (a RouteScenario) from its first point; ValueError if refused."""
        with self._lock:
            previous, self._route = self._route, route
        # Atomically: one check, one restart and one log line for the three (they were three).
        result = self.set_parameters_atomically([Parameter('scenario', value=PATH),
                                                 Parameter('t_start', value=0.0),
                                                 Parameter('t_end', value=0.0)])
        if not result.successful:
            with self._lock:
                self._route = previous
            raise ValueError(result.reason)

    def _apply(self, changed, playing):
        """After an accepted set: commit it; restart the playback if it changed what plays."""
        self._commit(playing)
        with self._playback_lock:
            if 'time_scale' in changed:  # a new speed (0: pause) continues where playback is
                self._playback.set_scale(changed['time_scale'], self._time.now_s())
            self._playback.loop = self._params.loop
        # loop:=true after the playback reached t_end repeats it, as the stop message says.
        repeat = changed.get('loop') is True and (
            self._stopped and self._stop_state == 'finished'
            or self._stop_state == 'holding the final pose')
        if repeat or PARAMETERS.restarts(changed):
            self._restart_playback()
            self.get_logger().info("parameters changed: playing '%s' from t = %g s"
                                   % (playing[0], playing[1][0]))

    # --- service --------------------------------------------------------------------------

    def _on_get_state(self, request, response):
        try:
            state = self._state_for(request, MAX_TIMES_PER_REQUEST)
            stamp = self.get_clock().now().to_msg()
            response.states = [state_to_msg(state, i, self._params.frame_id, stamp)
                               for i in range(state.times.size)]
            response.success = True
            response.message = ''
        except ValueError as error:  # includes ChainError
            response.success = False
            response.message = str(error)
            response.states = []
        return response

    def _on_get_state_table(self, request, response):
        try:
            if len(request.times) == 0:
                raise ValueError('give 1 to %d times' % MAX_TABLE_TIMES)
            state_table(self._state_for(request, MAX_TABLE_TIMES), response)
            response.success = True
        except ValueError as error:  # includes ChainError
            response = GetStateTable.Response(success=False, message=str(error))
        return response

    def _state_for(self, request, limit):
        """Core ChainState for a GetState(Table) request of at most ``limit`` times."""
        with self._lock:
            playing, scenario = self._playing[0], self._playing[2]
        name = request.scenario or playing
        own = (name == playing and request.pitch in (0.0, scenario.pitch)
               and request.head_speed in (0.0, scenario.head_speed))
        if not own:
            scenario = None
        if scenario is None:
            scenario = request_scenario(name, request.pitch, request.head_speed, self._dragon,
                                        self._route)
        times = np.asarray(request.times, dtype=float)
        if times.size == 0:
            times = np.array([self.scenario_time()[0]]) if own else np.array([0.0])
        if times.size > limit:
            hint = (' (or get_state_table, up to %d)' % MAX_TABLE_TIMES
                    if limit < MAX_TABLE_TIMES else '')
            raise ValueError('at most %d times per request, got %d: split the request%s'
                             % (limit, times.size, hint))
        if not np.all((times >= SCENARIO_TIME.low) & (times <= SCENARIO_TIME.high)):
            raise ValueError('times must be in %s' % SCENARIO_TIME.range_text())
        # Budget (time x handles, up front): OverBudget is a ValueError, answered as a refusal.
        from .request_budget import check, state_budget, state_estimate
        check('get_state_table' if limit == MAX_TABLE_TIMES else 'get_state', state_estimate(
            times.size, scenario.geometry.n_benches + 1, limit == MAX_TABLE_TIMES),
            state_budget())
        return scenario.state(times)

    # --- stop -----------------------------------------------------------------------------

    def destroy_node(self):
        """Stop the path worker first (a path check in progress ends at a checkpoint)."""
        self._path_input.close()
        return super().destroy_node()

    def finish(self, executor, hurry):
        """After the stop: the readers acknowledge the last frames (``publishing.wait_acked``)."""
        if not wait_acked((self._state_pub, self._pose_pub), hurry):
            self.get_logger().warning('stopped before every reader acknowledged the last frames')


def main(args=None):
    """Run the kinematics node until SIGINT / SIGTERM (exit code 2: configuration error)."""
    return run(KinematicsNode, NAME, args,
               executor_factory=lambda: QueuedOnceExecutor(num_threads=3))


if __name__ == '__main__':
    raise SystemExit(main())
