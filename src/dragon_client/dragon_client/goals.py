"""
The planner's turnaround action as a goal handle: feedback, cancel, a typed result.

``TurnaroundGoal`` sends one ``OptimizeTurnaround`` goal when it is made and returns once the
planner has accepted it (a refusal: ``DragonError`` with the planner's reason). ``feedback``
(a callable, or None) gets a ``TurnaroundFeedback`` per generation, in the thread of the
executor that spins the client's node (keep it short; an exception it raises is kept and
raised again by ``result()``); ``latest_feedback`` and ``feedback_count`` say what came.
``cancel()`` asks the planner to stop; ``result()`` waits for the end: a
``PlanTurnaroundResult``, ``DragonCanceled`` (``.result``: the best design so far) after a
cancel, ``DragonError`` for an abort, ``DragonTimeout`` at the bound (the goal runs on; cancel it
if you no longer want it). The goal request is sent once (a copy would run the GA twice); the
result request, which only reads what the planner keeps, is sent again when the goal's status
says it has ended and no result came within ``resend_s``.
"""

import threading
import time

from action_msgs.msg import GoalStatus

from .calls import MAX_RESENDS, SETTLE_S, wait_for_any, wait_ready
from .errors import DragonCanceled, DragonError
from .results import feedback_of, result_of

__all__ = ['NAME', 'TurnaroundGoal']

NAME = 'plan_turnaround_action'
_ENDED = (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_CANCELED, GoalStatus.STATUS_ABORTED)


class TurnaroundGoal:
    """One goal of ``planner/plan_turnaround_action`` (see the module docstring)."""

    def __init__(self, host, action_client, goal, feedback, timeout_s, resend_s, first=False):
        self._host, self._client, self._resend_s = host, action_client, resend_s
        self._user_feedback, self.feedback_error = feedback, None
        self.latest_feedback, self.feedback_count = None, 0
        self._deadline = time.monotonic() + timeout_s
        self._timeout_s = timeout_s
        wait_ready(action_client.server_is_ready, self._deadline, host, NAME)
        if first:   # a brand-new action client: as a service's first request (``calls``)
            time.sleep(SETTLE_S)
        sent = host.run(lambda: action_client.send_goal_async(
            goal, feedback_callback=self._on_feedback), timeout_s)
        arrived = threading.Event()
        sent.add_done_callback(lambda _: arrived.set())
        handle = wait_for_any([sent], arrived, self._deadline, action_client.server_is_ready,
                              host, NAME).result()
        if not handle.accepted:
            # The planner accepts every goal while it runs and aborts a bad one with the reason
            # (``result``); it rejects goals only while it shuts down.
            raise DragonError('the planner rejected the goal: it is shutting down', NAME)
        self._handle = handle
        self._arrived = threading.Event()
        self._results = [self._request_result()]
        self._ended_at = None
        self._result = None

    def _on_feedback(self, msg):
        """Keep the feedback and hand it on (in the executor's thread; never raises)."""
        self.latest_feedback = feedback_of(msg.feedback)
        self.feedback_count += 1
        if self._user_feedback is not None and self.feedback_error is None:
            try:
                self._user_feedback(self.latest_feedback)
            except Exception as error:  # noqa: B902 - raised again by result()
                self.feedback_error = error

    def _request_result(self):
        future = self._host.run(self._handle.get_result_async, self._timeout_s)
        future.add_done_callback(lambda _: self._arrived.set())
        return future

    def _tick(self, now):
        """Ask for the result again when the goal has ended and its result has not come."""
        if self._handle.status not in _ENDED or not self._resend_s:
            return
        if self._ended_at is None:
            self._ended_at = now
        elif (now - self._ended_at >= self._resend_s * len(self._results)
              and len(self._results) <= MAX_RESENDS):
            self._results.append(self._request_result())

    def done(self):
        """Whether the result has arrived."""
        return any(f.done() for f in self._results)

    def cancel(self, timeout_s=None):
        """Ask the planner to cancel the goal; return whether it took the request."""
        timeout_s = self._timeout_s if timeout_s is None else timeout_s
        future = self._host.run(self._handle.cancel_goal_async, timeout_s)
        arrived = threading.Event()
        future.add_done_callback(lambda _: arrived.set())
        answer = wait_for_any([future], arrived, time.monotonic() + timeout_s,
                              self._client.server_is_ready, self._host, NAME).result()
        return len(answer.goals_canceling) > 0

    def result(self, timeout_s=None):
        """
        Wait for the goal's end; return its ``PlanTurnaroundResult``.

        ``timeout_s``: from now (default: what is left of the call's bound). Raises
        DragonCanceled (``.result`` the best so far), DragonError, DragonTimeout.
        """
        if self._result is None:
            deadline = self._deadline if timeout_s is None else time.monotonic() + timeout_s
            done = wait_for_any(self._results, self._arrived, deadline,
                                self._client.server_is_ready, self._host, NAME, self._tick)
            self._result = done.result()
        if self.feedback_error is not None:
            raise self.feedback_error
        status, answer = self._result.status, self._result.result
        if status == GoalStatus.STATUS_SUCCEEDED and answer.success:
            return result_of(NAME, answer)
        if status == GoalStatus.STATUS_CANCELED:
            raise DragonCanceled(answer.message or 'canceled', NAME, result_of(NAME, answer))
        raise DragonError(answer.message or 'the goal ended with status %d' % status, NAME)
