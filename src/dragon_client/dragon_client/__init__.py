"""
A client of the Bench Dragon graph for other robot stacks (as nav2_simple_commander is Nav2's).

``DragonClient`` calls the graph's services and its action with keyword arguments and returns
typed, frozen results (numpy arrays for poses and tables); every failure is a ``DragonError``
(``DragonTimeout``, ``DragonUnavailable``, ``DragonCanceled``). Pure rclpy and the interfaces:
no core of the project, no package above. docs/client.md: every method, the threading model.

Modules: ``client`` (the class), ``calls`` (a call with a bound; the first-call resend),
``goals`` (the turnaround action's goal), ``following`` (paths out, poses in), ``hosts`` (its
own node or the caller's), ``requests`` (keyword arguments into requests), ``results`` (answers
into frozen dataclasses), ``errors``.
"""

from .client import DEFAULT_TIMEOUT_S, DragonClient, RESEND_S
from .errors import DragonCanceled, DragonError, DragonTimeout, DragonUnavailable
from .goals import TurnaroundGoal
from .results import Arc, CoilInLimitResult, FirstContactResult, GetStateResult
from .results import MaxHeadSpeedResult, PathHeadSpeedResult, PlanTurnaroundResult, Poses
from .results import SearchPitchResult, SetPathResult, State, StateTable, TurnaroundFeedback

__all__ = ['Arc', 'CoilInLimitResult', 'DEFAULT_TIMEOUT_S', 'DragonCanceled', 'DragonClient',
           'DragonError', 'DragonTimeout', 'DragonUnavailable', 'FirstContactResult',
           'GetStateResult', 'MaxHeadSpeedResult', 'PathHeadSpeedResult',
           'PlanTurnaroundResult', 'Poses', 'RESEND_S', 'SearchPitchResult', 'SetPathResult',
           'State', 'StateTable', 'TurnaroundFeedback', 'TurnaroundGoal']
