"""
The planner node: the contest's questions as ROS 2 services (and the GA as an action).

Serves (node-owned names; with an all-default request each answers the contest's question):
  ~/search_pitch             SearchPitch       minimal pitch, Illinois root finder on the margin
  ~/plan_turnaround          PlanTurnaround    turnaround S-curve by the genetic algorithm
  ~/coil_in_limit            CoilInLimit       first contact while coiling in
  ~/max_head_speed           MaxHeadSpeed      largest head speed under the handle limit
  ~/first_contact            FirstContact      first contact on a path of the client's own
  ~/path_head_speed          PathHeadSpeed     largest head speed on such a path
  ~/plan_turnaround_action   OptimizeTurnaround (action)  the GA with feedback and cancel
Publishes:
  ~/plan                     TurnaroundPlan    latest plan, transient local depth 1
  /diagnostics               (diagnostic_msgs) 1 Hz: requests served / refused / timed out and
                                               the last duration per service, busy workers
(all types from dragon_msgs)

Each service and the action has its own callback group on a multi-threaded executor and its own
``BoundedWorker``, so a long search never blocks the other services or the parameter services;
a second request to a busy service waits its turn. Every request has a time bound (parameter
``request_timeout_s``) and a budget (the ``*_estimate`` beside each core's search): its
estimated work, at the placement throughput measured once at start, must fit the time bound and
its estimated peak memory the ``request_memory_mb`` parameter, or it is refused at once with
the reason. A request that
times out (or a goal that is cancelled, or the node stopping) is stopped at the next checkpoint
of the cores (``dragon_kinematics.interrupt``), so the service is free again right after; a
cancelled goal ends CANCELED with the best design so far. An invalid request gets ``success:
false`` with the reason (``planner_requests``); no request can raise out of a callback.
"""

import contextlib
import threading
import time
import traceback

from dragon_collision.contact_search import coil_in_limit, coil_in_limit_estimate, NoContact
from dragon_collision.route_contact import first_contact_estimate, first_contact_on_route
from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import DRAGON, GA_GENERATIONS, GA_POPULATION
from dragon_kinematics.interrupt import deadline_after, Interrupted, stop_when
from dragon_kinematics.request_budget import Budget, check, measure_throughput
from dragon_kinematics.scenarios import route_scenario
from dragon_msgs.action import OptimizeTurnaround
from dragon_msgs.msg import TurnaroundPlan
from dragon_msgs.srv import CoilInLimit, FirstContact, MaxHeadSpeed, PathHeadSpeed
from dragon_msgs.srv import PlanTurnaround, SearchPitch
from dragon_ros import qos_overrides
from dragon_ros.diagnostics import CallStats, HARDWARE_ID, services_status, Updater
from dragon_ros.introspection import introspect
from dragon_ros.node_runner import run, StopsWork
from dragon_ros.parameters import declare_dragon, ParameterTable, Setting
from dragon_ros.parameters import warn_unknown_overrides
from dragon_ros.publishing import publish
from dragon_ros.rclpy_private import QueuedOnceExecutor
import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node

from .bounded_worker import BoundedWorker, describe_failure, STOP_GRACE_S
from .bounded_worker import WorkerTimeout
from .design_cache import DesignCache
from .head_speed import max_head_speed, max_head_speed_estimate, max_head_speed_on_route
from .head_speed import path_head_speed_estimate
from .pitch_search import search_pitch, search_pitch_estimate
from .planner_messages import dragon_plan_message, fill_coil_in_limit, fill_first_contact
from .planner_messages import fill_max_head_speed, fill_path_head_speed, fill_plan
from .planner_messages import fill_search_pitch, plan_message
from .planner_requests import coil_in_limit_args, first_contact_args, max_head_speed_args
from .planner_requests import path_head_speed_args, search_pitch_args
from .turnaround_requests import turnaround_args
from .turnaround_search import ga_reserve_s, plan_turnaround, turnaround_estimate

NAME = 'planner'
PLAN_QOS = qos_overrides.publisher_profile('planner/plan')
# The GA stops itself at this share of the time bound at the latest (earlier by the time its
# result's whole-motion check needs, down to half the bound) and answers with its best so far.
GA_SHARE_OF_BOUND = 0.9
GA_SHARE_MIN = 0.5
MIB = 2 ** 20


# Every parameter applies to the requests that come after it is set.
PARAMETERS = ParameterTable(
    Setting('request_timeout_s', 60.0, 'Time bound of one request (s)', 0.1, 3600.0),
    Setting('request_memory_mb', 1024, 'Memory budget of one request (MiB)', 16, 1048576),
    # The same ranges as a request's own fields (one table): a default no request could ask
    # for would make every request that leaves the field at 0 fail.
    Setting.of_quantity(GA_POPULATION, name='ga_population'),
    Setting.of_quantity(GA_GENERATIONS, name='ga_generations'),
    Setting('frame_id', 'dragon', 'Frame of the published plan'))


class PlannerNode(Node, StopsWork):
    """Adapter between the planner's services and the pure planning cores."""

    def __init__(self, **kwargs):
        super().__init__(NAME, **kwargs)
        self._params = PARAMETERS.declare(self)
        # The services compute for the graph's dragon (read-only, the same for every node).
        self._dragon = declare_dragon(self, DRAGON, Dragon)
        self._stopping = False
        self._in_flight = 0                 # callbacks running now (stop_work waits for them)
        self._idle = threading.Condition()
        self._throughput = measure_throughput()
        PARAMETERS.watch(self, self._params)   # every value applies to the next request
        self._plan_pub = qos_overrides.publisher(self, TurnaroundPlan, '~/plan', PLAN_QOS)
        # Designs evaluated and motions checked, reused by later requests and the start-up plan.
        self._designs = DesignCache()
        self._workers = {}
        self._dragon_services = [
            self._serve(SearchPitch, 'search_pitch', self._search_pitch),
            self._serve(PlanTurnaround, 'plan_turnaround', self._plan_turnaround),
            self._serve(CoilInLimit, 'coil_in_limit', self._coil_in_limit),
            self._serve(MaxHeadSpeed, 'max_head_speed', self._max_head_speed),
            self._serve(FirstContact, 'first_contact', self._first_contact),
            self._serve(PathHeadSpeed, 'path_head_speed', self._path_head_speed)]
        self._workers['plan_turnaround_action'] = BoundedWorker('plan_turnaround_action',
                                                                'request_timeout_s')
        introspect(self, self._dragon_services)
        warn_unknown_overrides(self)
        self._calls = CallStats(self._workers)
        Updater(self, HARDWARE_ID).add('services', lambda: services_status(
            self._calls.snapshot(), [n for n, w in self._workers.items() if w.busy]))
        self._action = ActionServer(
            self, OptimizeTurnaround, '~/plan_turnaround_action', self._execute_action,
            goal_callback=self._on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT,
            callback_group=MutuallyExclusiveCallbackGroup(),
            goal_service_qos_profile=qos_overrides.service_profile(),
            result_service_qos_profile=qos_overrides.service_profile(),
            cancel_service_qos_profile=qos_overrides.service_profile())
        self._startup_timer = self.create_timer(0.0, self._publish_contest_plan,
                                                callback_group=MutuallyExclusiveCallbackGroup())
        self.get_logger().info('planner ready (request time bound %g s, memory budget %d MiB, '
                               '%.3g handle placements/s)' % (
                                   self._params.request_timeout_s, self._params.request_memory_mb,
                                   self._throughput))

    def _running(self):
        return not self._stopping and rclpy.ok(context=self.context)

    def stop_work(self, timeout_s=STOP_GRACE_S + 1.0):
        """
        Stop every running computation and wait (up to ``timeout_s``) for the callbacks.

        Called before the executor shuts down: a goal answered after its node was destroyed
        raised RCLError (its status publisher was gone).
        """
        self._stopping = True
        for worker in self._workers.values():
            worker.stop('the planner is shutting down')
        with self._idle:
            self._idle.wait_for(lambda: self._in_flight == 0, timeout_s)

    @contextlib.contextmanager
    def _callback(self):
        """Count a running service or goal callback (see stop_work)."""
        with self._idle:
            self._in_flight += 1
        try:
            yield
        finally:
            with self._idle:
                self._in_flight -= 1
                self._idle.notify_all()

    def _budget(self):
        params = self._params
        return Budget(params.request_timeout_s, params.request_memory_mb * MIB, self._throughput,
                      'request_timeout_s', 'request_memory_mb %d' % params.request_memory_mb)

    def _ga_deadline(self, args):
        """When the GA stops itself (see GA_SHARE_OF_BOUND): a predicate, no arguments."""
        reserve = ga_reserve_s(args, self._budget())
        bound_s = self._params.request_timeout_s
        share = min(GA_SHARE_OF_BOUND, max(GA_SHARE_MIN, 1.0 - reserve / bound_s))
        return deadline_after(share * bound_s)

    def _bounded(self, name, work):
        """Run ``work`` on the worker ``name`` within the time bound; return (value, reason)."""
        started, value, reason, outcome = time.monotonic(), None, None, 'served'
        try:
            value = self._workers[name].run(work, self._params.request_timeout_s, self._running)
        except Exception as error:  # noqa: B902 - a request must never kill the node
            reason, foreseen = describe_failure(error)
            outcome = 'timed_out' if isinstance(error, WorkerTimeout) else 'refused'
            if not foreseen:
                self.get_logger().error('%s failed:\n%s' % (name, traceback.format_exc()))
        self._calls.record(name, outcome, time.monotonic() - started)
        self.get_logger().info('%s: %s in %.3f s%s' % (
            name, 'refused' if reason else 'ok', time.monotonic() - started,
            ' (%s)' % reason if reason else ''))
        return value, reason

    def _serve(self, srv_type, name, handler):
        """Create the service ``~/name``: ``handler(request, response)`` on its own worker."""
        self._workers[name] = BoundedWorker(name, 'request_timeout_s')

        def callback(request, response):
            # The worker fills a response of its own: an abandoned one must not touch ours.
            with self._callback():
                answer, reason = self._bounded(name, lambda: handler(request,
                                                                     srv_type.Response()))
            if reason is not None:
                response.success, response.message = False, reason
                return response
            answer.success = True
            return answer
        return self.create_service(srv_type, '~/' + name, callback,
                                   callback_group=MutuallyExclusiveCallbackGroup(),
                                   qos_profile=qos_overrides.service_profile())

    def _stamp(self):
        return self.get_clock().now().to_msg()

    def _priced(self, name, args_of, estimate_of, request):
        """Return ``args_of``'s checked request of service ``name``, its estimate in budget."""
        req = args_of(request, self._dragon)
        check(name, estimate_of(req), self._budget())
        return req

    def _search_pitch(self, request, response):
        req = self._priced('search_pitch', search_pitch_args, search_pitch_estimate, request)
        result = search_pitch(pitch_min=req.pitch_min, pitch_max=req.pitch_max,
                              tolerance=req.tolerance, turnaround_radius=req.turnaround_radius,
                              method=req.method, geometry=req.geometry, theta0=req.theta0)
        return fill_search_pitch(result, response, req.method, req.turnaround_radius)

    def _turnaround_args(self, request):
        """Check a turnaround request or goal; the GA's defaults come from the parameters."""
        return turnaround_args(request, self._dragon, self._params.ga_population,
                               self._params.ga_generations)

    def _plan_turnaround(self, request, response):
        args = self._turnaround_args(request)
        check('plan_turnaround', turnaround_estimate(args, self._budget()),
              self._budget())
        result = plan_turnaround(args, should_stop=self._ga_deadline(args),
                                 designs=self._designs)
        self._publish_plan(result, args)
        return fill_plan(result, response, args.turnaround_radius)

    def _coil_in_limit(self, request, response):
        req = self._priced('coil_in_limit', coil_in_limit_args, coil_in_limit_estimate, request)
        try:
            result = coil_in_limit(pitch=req.pitch, head_speed=req.head_speed,
                                   geometry=req.geometry, theta0=req.theta0)
        except NoContact as answer:    # an answer too: success with contact false
            result = answer
        return fill_coil_in_limit(result, response, self._params.frame_id, self._stamp())

    def _max_head_speed(self, request, response):
        req = self._priced('max_head_speed', max_head_speed_args, max_head_speed_estimate, request)
        result = max_head_speed(pitch=req.pitch, turnaround_radius=req.turnaround_radius,
                                speed_limit=req.speed_limit, t_start=req.t_start,
                                t_end=req.t_end, geometry=req.geometry, shape=req.shape)
        return fill_max_head_speed(result, response)

    def _first_contact(self, request, response):
        req = self._priced('first_contact', first_contact_args, first_contact_estimate, request)
        scenario = route_scenario(req.route, req.head_speed, req.geometry)
        return fill_first_contact(first_contact_on_route(scenario), response,
                                  scenario.t_default[1])

    def _path_head_speed(self, request, response):
        req = self._priced('path_head_speed', path_head_speed_args, path_head_speed_estimate,
                           request)
        result = max_head_speed_on_route(req.route, speed_limit=req.speed_limit,
                                         geometry=req.geometry)
        return fill_path_head_speed(result, response, req.speed_limit)

    def _publish_plan(self, result, args):
        publish(self, self._plan_pub, plan_message(
            args.pitch, args.turnaround_radius, result.shape, result.arcs, result.total_length,
            result.collision_free, self._params.frame_id, self._stamp()))

    def _publish_contest_plan(self):
        """
        Latch the dragon's S-curve (entering at the turnaround circle) for late joiners.

        Its whole motion is checked here, at start, and kept: the default plan_turnaround
        request asks for the same design and answers from it.  Stops with the node.
        """
        self.destroy_timer(self._startup_timer)
        try:
            with stop_when(lambda: not self._running(), 'the planner is shutting down'):
                plan = dragon_plan_message(self._dragon, self._params.frame_id, self._stamp(),
                                           self._designs)
        except Interrupted:
            return
        except ValueError as error:
            self.get_logger().error("could not evaluate the dragon's S-curve: %s" % error)
            return
        publish(self, self._plan_pub, plan)

    def _on_goal(self, goal):
        # An action's goal response carries no reason: a goal that must be refused is accepted
        # and aborted at once with the reason in its result (``_run_goal``), as nav2 does.
        return GoalResponse.ACCEPT if self._running() else GoalResponse.REJECT

    def _goal_args(self, goal):
        """Return the goal's TurnaroundRequest, checked and within budget; ValueError if not."""
        args = self._turnaround_args(goal)
        check('plan_turnaround_action', turnaround_estimate(args, self._budget()),
              self._budget())
        return args

    def _execute_action(self, goal_handle):
        with self._callback():
            return self._run_goal(goal_handle)

    def _run_goal(self, goal_handle):
        try:
            args = self._goal_args(goal_handle.request)
        except ValueError as error:
            self.get_logger().warning('refused a turnaround goal: %s' % error)
            goal_handle.abort()
            return OptimizeTurnaround.Result(success=False, message=str(error))
        past = self._ga_deadline(args)

        def on_generation(generation, best_length, best_fitness):
            goal_handle.publish_feedback(OptimizeTurnaround.Feedback(
                generation=int(generation), best_length=float(best_length),
                best_fitness=float(best_fitness)))

        def cancelled():
            return goal_handle.is_cancel_requested or not self._running()

        def should_stop():
            return cancelled() or past()
        # should_stop is a stop check of the cores: a cancel ends the GA inside a generation,
        # even inside a design's evaluation, with its best design so far.
        result, reason = self._bounded('plan_turnaround_action', lambda: plan_turnaround(
            args, on_generation=on_generation, should_stop=should_stop,
            verify_stop=cancelled, designs=self._designs))
        if reason is not None:
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                return OptimizeTurnaround.Result(success=False, message='canceled: ' + reason)
            goal_handle.abort()
            return OptimizeTurnaround.Result(success=False, message=reason)
        self._publish_plan(result, args)
        result_msg = fill_plan(result, OptimizeTurnaround.Result(), args.turnaround_radius)
        result_msg.success = not goal_handle.is_cancel_requested and self._running()
        if result_msg.success:
            goal_handle.succeed()
        elif goal_handle.is_cancel_requested:
            result_msg.message = 'canceled; best so far: ' + result_msg.message
            goal_handle.canceled()
        else:
            result_msg.message = 'the planner is shutting down; best so far: ' + \
                result_msg.message
            goal_handle.abort()
        return result_msg


def main(args=None):
    """Run the planner node until SIGINT / SIGTERM (exit code 2: configuration error)."""
    return run(PlannerNode, NAME, args,
               executor_factory=lambda: QueuedOnceExecutor(num_threads=4))


if __name__ == '__main__':
    raise SystemExit(main())
