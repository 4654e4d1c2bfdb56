"""
The planner node: the contest's questions as ROS 2 services (and the GA as an action).

Serves (node-owned names; with an all-default request each answers the contest's question):
  ~/search_pitch             SearchPitch       minimal pitch, improved golden section
  ~/plan_turnaround          PlanTurnaround    turnaround S-curve by the genetic algorithm
  ~/coil_in_limit            CoilInLimit       first contact while coiling in
  ~/max_head_speed           MaxHeadSpeed      largest head speed under the handle limit
  ~/plan_turnaround_action   OptimizeTurnaround (action)  the GA with feedback and cancel
Publishes:
  ~/plan                     TurnaroundPlan    latest plan, transient local depth 1
(all types from dragon_msgs)

Each service has its own callback group on a multi-threaded executor, so a long search never blocks
the other services or the parameter services; a second request to a busy service waits its turn.
Every request has a time bound (parameter ``request_timeout_s``). An invalid request gets
``success: false`` with the reason; no request can raise out of a callback.
"""

import math
import threading
import time
import traceback

from dragon_collision.contact_search import coil_in_limit
from dragon_kinematics import contest, ros_signals
from dragon_kinematics.refusal import shown
from dragon_kinematics.ros_parameters import declare, warn_unknown_overrides
from dragon_kinematics.ros_publish import publish
from dragon_kinematics.ros_state import state_to_msg
from dragon_kinematics.s_curve import s_curve
from dragon_kinematics.scenarios import ChainState
from dragon_msgs.action import OptimizeTurnaround
from dragon_msgs.msg import ArcSegment, TurnaroundPlan
from dragon_msgs.srv import CoilInLimit, MaxHeadSpeed, PlanTurnaround, SearchPitch
import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from .head_speed import max_head_speed
from .line_search import METHODS
from .pitch_search import DEFAULT_BRACKET, search_pitch
from .turnaround_ga import evaluate_design, plan_turnaround

# Requests outside these ranges are refused: inside them every computation ends in seconds.
PITCH_RANGE_M = (0.05, 10.0)
HEAD_SPEED_RANGE_M_S = (1e-3, 100.0)
RADIUS_RANGE_M = (0.5, 100.0)
RATIO_RANGE = (0.05, 20.0)
SPEED_LIMIT_RANGE_M_S = (1e-3, 1000.0)
MAX_WINDOW_S = 2000.0
# One generation must fit a time bound: a design is checked over the whole motion (~0.1-3 s).
MAX_POPULATION = 1000
MAX_GENERATIONS = 100000
MIN_TOLERANCE_M = 1e-12

# The contest's S-curve (pitch m, entry radius m, ratio): latched at start for late joiners.
CONTEST_TURNAROUND = (contest.TURNAROUND_PITCH_M, contest.TURNAROUND_RADIUS_M,
                      contest.RADIUS_RATIO)

PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _finite(**values):
    """Raise ValueError naming the first field that is NaN or infinite."""
    for name, value in values.items():
        if not math.isfinite(value):
            raise ValueError('%s must be finite, got %r' % (name, value))


def _non_negative(**values):
    _finite(**values)
    for name, value in values.items():
        if value < 0.0:
            raise ValueError('%s must be >= 0 (0 = default), got %r' % (name, value))


def _or(value, default):
    return value if value != 0 else default


def _within(name, value, bounds, unit):
    """Raise ValueError unless ``value`` lies in the closed interval ``bounds``."""
    low, high = bounds
    if not low <= value <= high:
        raise ValueError('%s must be in [%g, %g] %s, got %r' % (name, low, high, unit, value))
    return value


def arc_msgs(arcs):
    """Convert core Arc objects to ArcSegment messages."""
    out = []
    for arc in arcs:
        msg = ArcSegment()
        msg.center.x, msg.center.y = float(arc.center[0]), float(arc.center[1])
        msg.radius = float(arc.radius)
        msg.start_angle = float(arc.start_angle)
        msg.sweep_angle = float(arc.sweep_angle)
        msg.length = float(arc.length)
        out.append(msg)
    return out


class PlannerNode(Node):
    """Adapter between the planner's services and the pure planning cores."""

    def __init__(self, **kwargs):
        super().__init__('planner', **kwargs)
        self._timeout_s = declare(self, 'request_timeout_s', 60.0,
                                  'Time bound of one request (s)', 0.1, 3600.0)
        self._population = declare(self, 'ga_population', 12,
                                   'Default GA population size', 2, 10000)
        self._generations = declare(self, 'ga_generations', 12,
                                    'Default GA generation cap', 1, 100000)
        self._frame_id = declare(self, 'frame_id', 'dragon', 'Frame of the published plan')
        warn_unknown_overrides(self)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._plan_pub = self.create_publisher(TurnaroundPlan, '~/plan', PLAN_QOS)
        self._workers = {}
        self._dragon_services = []
        for srv_type, name, handler in (
                (SearchPitch, '~/search_pitch', self._search_pitch),
                (PlanTurnaround, '~/plan_turnaround', self._plan_turnaround),
                (CoilInLimit, '~/coil_in_limit', self._coil_in_limit),
                (MaxHeadSpeed, '~/max_head_speed', self._max_head_speed)):
            self._dragon_services.append(self.create_service(
                srv_type, name, self._guarded(handler),
                callback_group=MutuallyExclusiveCallbackGroup()))
        self._action = ActionServer(
            self, OptimizeTurnaround, '~/plan_turnaround_action', self._execute_action,
            goal_callback=self._on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT,
            callback_group=MutuallyExclusiveCallbackGroup())
        self._startup_timer = self.create_timer(0.0, self._publish_contest_plan,
                                                callback_group=MutuallyExclusiveCallbackGroup())
        self.get_logger().info('planner ready (request time bound %g s)' % self._timeout_s)

    def _on_set_parameters(self, parameters):
        from rcl_interfaces.msg import SetParametersResult
        for parameter in parameters:
            if parameter.name == 'request_timeout_s':
                self._timeout_s = parameter.value
            elif parameter.name == 'ga_population':
                self._population = parameter.value
            elif parameter.name == 'ga_generations':
                self._generations = parameter.value
            elif parameter.name == 'frame_id':
                self._frame_id = parameter.value
        return SetParametersResult(successful=True)

    # --- plumbing ---------------------------------------------------------------------------

    def _deadline(self, share=0.9):
        """Return a predicate that turns true after ``share`` of the request time bound."""
        deadline = time.monotonic() + share * self._timeout_s

        def past():
            return time.monotonic() > deadline
        return past

    def _guarded(self, handler):
        """
        Wrap a handler: run it on the service's own worker within the time bound.

        A request is refused (``success: false`` with the reason) when it is invalid, when it
        overruns ``request_timeout_s`` (its computation is abandoned and the service stays busy
        until it ends), or when the service is still busy with an abandoned one. Nothing raises
        out of the callback.
        """
        name = handler.__name__.lstrip('_')
        worker = self._workers[name] = {'thread': None}

        def callback(request, response):
            started = time.monotonic()
            try:
                running = worker['thread']
                if running is not None and running.is_alive():
                    raise ValueError('busy: an earlier %s request overran its time bound and is '
                                     'still running; try again later' % name)
                outcome = {}
                # The worker fills its own response: an abandoned one must not touch ours.
                scratch = type(response)()

                def work():
                    try:
                        handler(request, scratch)
                    except BaseException as error:  # noqa: B902 - handed to the callback
                        outcome['error'] = error
                # A daemon thread: an abandoned computation must not keep the process alive
                # after SIGINT (a thread pool's workers are joined at exit).
                thread = worker['thread'] = threading.Thread(target=work, name=name, daemon=True)
                thread.start()
                deadline = started + self._timeout_s
                while thread.is_alive() and time.monotonic() < deadline:
                    thread.join(0.1)
                    if not rclpy.ok(context=self.context):
                        raise ValueError('the planner is shutting down')
                if thread.is_alive():
                    raise TimeoutError()
                if 'error' in outcome:
                    raise outcome['error']
                response = scratch
                response.success = True
            except TimeoutError:
                response.success = False
                response.message = 'timed out after %g s (request_timeout_s)' % self._timeout_s
            except ValueError as error:  # invalid request, or geometry that cannot be placed
                response.success = False
                response.message = str(error) or type(error).__name__
            except Exception as error:  # noqa: B902 - a request must never kill the node
                response.success = False
                response.message = 'internal error: %s: %s' % (type(error).__name__, error)
                self.get_logger().error('%s failed:\n%s' % (name, traceback.format_exc()))
            self.get_logger().info('%s: %s in %.3f s%s' % (
                name, 'ok' if response.success else 'refused', time.monotonic() - started,
                '' if response.success else ' (%s)' % response.message))
            return response
        return callback

    # --- services ---------------------------------------------------------------------------

    def _search_pitch(self, request, response):
        _non_negative(pitch_min=request.pitch_min, pitch_max=request.pitch_max,
                      tolerance=request.tolerance, turnaround_radius=request.turnaround_radius)
        if request.pitch_min == 0.0 and request.pitch_max == 0.0:
            low, high = DEFAULT_BRACKET
        else:
            low, high = request.pitch_min, request.pitch_max
        if not low < high:
            raise ValueError('need pitch_min < pitch_max, got [%r, %r]' % (low, high))
        _within('pitch_min', low, PITCH_RANGE_M, 'm')
        _within('pitch_max', high, PITCH_RANGE_M, 'm')
        tolerance = _within('tolerance', _or(request.tolerance, 1e-6),
                            (MIN_TOLERANCE_M, high - low), 'm')
        radius = _within('turnaround_radius',
                         _or(request.turnaround_radius, contest.TURNAROUND_RADIUS_M),
                         RADIUS_RANGE_M, 'm')
        method = request.method or 'improved_golden'
        if method not in METHODS:
            raise ValueError('method must be one of %s, got %s' % (', '.join(METHODS),
                                                                   shown(method)))
        result = search_pitch(low, high, tolerance, turnaround_radius=radius, method=method)
        response.pitch = float(result.pitch)
        response.iterations = int(result.iterations)
        response.evaluations = int(result.evaluations)
        response.history_lower = [float(v) for v in result.lower_history]
        response.history_upper = [float(v) for v in result.upper_history]
        response.message = 'minimal pitch %.6f m (%s, %d evaluations)' % (
            result.pitch, method, result.evaluations)

    def _turnaround_args(self, request):
        _non_negative(pitch=request.pitch, turnaround_radius=request.turnaround_radius,
                      radius_ratio=request.radius_ratio)
        population = request.population or self._population
        if not 2 <= population <= MAX_POPULATION:
            raise ValueError('population must be in [2, %d], got %d'
                             % (MAX_POPULATION, population))
        generations = request.generations or self._generations
        if generations > MAX_GENERATIONS:
            raise ValueError('generations must be at most %d, got %d'
                             % (MAX_GENERATIONS, generations))
        return {'pitch': _within('pitch', _or(request.pitch, contest.TURNAROUND_PITCH_M),
                                 PITCH_RANGE_M, 'm'),
                'turnaround_radius': _within(
                    'turnaround_radius',
                    _or(request.turnaround_radius, contest.TURNAROUND_RADIUS_M),
                    RADIUS_RANGE_M, 'm'),
                'radius_ratio': _within('radius_ratio',
                                        _or(request.radius_ratio, contest.RADIUS_RATIO),
                                        RATIO_RANGE, ''),
                'population': population, 'generations': generations, 'seed': request.seed}

    def _fill_plan(self, result, target, args):
        target.arcs = arc_msgs(result.arcs)
        target.total_length = float(result.total_length)
        target.collision_free = bool(result.collision_free)
        target.best_fitness = [float(v) for v in result.best_fitness]
        target.message = (
            'S-curve %.6f m (entry radius %.6f m, ratio %.6f), %s; the tangent S-curve entering '
            'at the %.3g m circle is %.6f m: %s%s' % (
                result.total_length, result.entry_radius, result.radius_ratio,
                'collision free' if result.collision_free else 'COLLIDES',
                args['turnaround_radius'], result.reference_length,
                'a later entry shortens it' if result.can_shorten else 'not shortened',
                '; stopped early after %d generations' % result.generations
                if result.stopped else ''))
        self._publish_plan(result, args)

    def _publish_plan(self, result, args):
        plan = TurnaroundPlan()
        plan.header.stamp = self.get_clock().now().to_msg()
        plan.header.frame_id = self._frame_id
        plan.pitch = float(args['pitch'])
        plan.turnaround_radius = float(args['turnaround_radius'])
        plan.radius_ratio = float(result.radius_ratio)
        plan.entry_radius = float(result.entry_radius)
        plan.arcs = arc_msgs(result.arcs)
        plan.total_length = float(result.total_length)
        plan.collision_free = bool(result.collision_free)
        publish(self, self._plan_pub, plan)

    def _publish_contest_plan(self):
        """Latch the contest's S-curve (ratio 2, entering at the 4.5 m circle) for late joiners."""
        self.destroy_timer(self._startup_timer)
        try:
            design = evaluate_design(*CONTEST_TURNAROUND)
            curve = s_curve(*CONTEST_TURNAROUND)
        except ValueError as error:
            self.get_logger().error('could not evaluate the contest S-curve: %s' % error)
            return
        plan = TurnaroundPlan()
        plan.header.stamp = self.get_clock().now().to_msg()
        plan.header.frame_id = self._frame_id
        plan.pitch, plan.turnaround_radius, plan.radius_ratio = CONTEST_TURNAROUND
        plan.entry_radius = contest.TURNAROUND_RADIUS_M
        plan.arcs = arc_msgs((curve.arc1, curve.arc2))
        plan.total_length = float(curve.total_length)
        plan.collision_free = bool(design.placeable and design.min_clearance > 0.0)
        publish(self, self._plan_pub, plan)

    def _plan_turnaround(self, request, response):
        args = self._turnaround_args(request)
        # The GA stops itself before the time bound and answers with its best so far.
        result = plan_turnaround(**args, should_stop=self._deadline())
        self._fill_plan(result, response, args)

    def _coil_in_limit(self, request, response):
        _non_negative(pitch=request.pitch, head_speed=request.head_speed)
        pitch = _within('pitch', _or(request.pitch, contest.COIL_IN_PITCH_M), PITCH_RANGE_M, 'm')
        head_speed = _within('head_speed', _or(request.head_speed, contest.HEAD_SPEED_M_S),
                             HEAD_SPEED_RANGE_M_S, 'm/s')
        result = coil_in_limit(pitch=pitch, head_speed=head_speed)
        response.time = float(result.time)
        response.bench_a, response.bench_b = int(result.bench_a), int(result.bench_b)
        state = result.state
        if not isinstance(state, ChainState):
            raise TypeError('coil_in_limit returned no ChainState')
        response.state = state_to_msg(state, 0, self._frame_id, self.get_clock().now().to_msg())
        response.message = 'first contact at t = %.6f s between benches %d and %d' % (
            result.time, result.bench_a, result.bench_b)

    def _max_head_speed(self, request, response):
        _finite(pitch=request.pitch, turnaround_radius=request.turnaround_radius,
                speed_limit=request.speed_limit, t_start=request.t_start, t_end=request.t_end)
        _non_negative(pitch=request.pitch, turnaround_radius=request.turnaround_radius,
                      speed_limit=request.speed_limit)
        if request.t_start == 0.0 and request.t_end == 0.0:
            t_start, t_end = contest.TURNAROUND_WINDOW_S
        else:
            t_start, t_end = request.t_start, request.t_end
        if not t_start < t_end:
            raise ValueError('need t_start < t_end, got [%r, %r]' % (t_start, t_end))
        if t_end - t_start > MAX_WINDOW_S:
            raise ValueError('the window may span at most %g s, got %g s'
                             % (MAX_WINDOW_S, t_end - t_start))
        result = max_head_speed(
            pitch=_within('pitch', _or(request.pitch, contest.TURNAROUND_PITCH_M),
                          PITCH_RANGE_M, 'm'),
            turnaround_radius=_within(
                'turnaround_radius', _or(request.turnaround_radius, contest.TURNAROUND_RADIUS_M),
                RADIUS_RANGE_M, 'm'),
            speed_limit=_within('speed_limit', _or(request.speed_limit, contest.SPEED_LIMIT_M_S),
                                SPEED_LIMIT_RANGE_M_S, 'm/s'),
            t_start=t_start, t_end=t_end)
        response.head_speed = float(result.head_speed)
        response.handle_index = int(result.handle_index)
        response.time = float(result.time)
        response.message = ('max head speed %.6f m/s (handle %d reaches the limit at t = %.6f s)'
                            % (result.head_speed, result.handle_index, result.time))

    # --- action -----------------------------------------------------------------------------

    def _on_goal(self, goal):
        try:
            self._turnaround_args(goal)
        except ValueError as error:
            self.get_logger().warning('rejected a turnaround goal: %s' % error)
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _execute_action(self, goal_handle):
        result_msg = OptimizeTurnaround.Result()
        args = self._turnaround_args(goal_handle.request)
        past = self._deadline()

        def on_generation(generation, best_length, best_fitness):
            feedback = OptimizeTurnaround.Feedback()
            feedback.generation = int(generation)
            feedback.best_length = float(best_length)
            feedback.best_fitness = float(best_fitness)
            goal_handle.publish_feedback(feedback)

        def should_stop():
            return goal_handle.is_cancel_requested or past() or not rclpy.ok(
                context=self.context)
        outcome = {}

        def work():
            try:
                outcome['result'] = plan_turnaround(**args, on_generation=on_generation,
                                                    should_stop=should_stop)
            except BaseException as error:  # noqa: B902 - handed to the execute callback
                outcome['error'] = error
        # The GA only looks at should_stop between generations, and one generation of a large
        # population can outlast the time bound: wait for it from here, bounded.
        thread = threading.Thread(target=work, name='plan_turnaround_action', daemon=True)
        thread.start()
        deadline = time.monotonic() + self._timeout_s
        while thread.is_alive() and time.monotonic() < deadline and rclpy.ok(
                context=self.context):
            thread.join(0.1)
        if thread.is_alive() or 'error' in outcome:
            result_msg.success = False
            error = outcome.get('error')
            result_msg.message = ('%s: %s' % (type(error).__name__, error) if error else
                                  'timed out after %g s (request_timeout_s)' % self._timeout_s)
            goal_handle.abort()
            return result_msg
        result = outcome['result']
        self._fill_plan(result, result_msg, args)
        if goal_handle.is_cancel_requested:
            result_msg.success = False
            result_msg.message = 'canceled; best so far: ' + result_msg.message
            goal_handle.canceled()
        else:
            result_msg.success = True
            goal_handle.succeed()
        return result_msg


def main(args=None):
    ros_signals.init(args=args)  # rclpy.init; signals stop the spin, not the context
    node = None
    executor = MultiThreadedExecutor(num_threads=4)
    try:
        # Built inside the try: a SIGINT while the node is still setting up exits cleanly too.
        node = PlannerNode()
        executor.add_node(node)
        ros_signals.spin(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        ros_signals.shutdown(executor, node)  # destroy the node, then rclpy.try_shutdown()


if __name__ == '__main__':
    main()
