"""
Typed, frozen results: every field of a service's response by name, numpy arrays for poses.

``result_of(name, response)`` turns the response of service ``name`` (its last name component,
e.g. 'coil_in_limit') into its result class; ``success`` is not a field (a result exists only
for a success: a refusal raises ``DragonError``). Units are SI as in the ``.srv`` files
(``src/dragon_msgs``): m, s, rad, m/s. Arrays are read-only numpy arrays. Handles are rows:
0 (head front) .. H - 1 (tail rear); a ``State``'s ``positions`` is (H, 2), a ``StateTable``'s
arrays are (H, T), one column per requested time.

>>> from dragon_msgs.srv import MaxHeadSpeed
>>> answer = MaxHeadSpeed.Response(success=True, head_speed=1.25, handle_index=3, time=11.6)
>>> result_of('max_head_speed', answer)
MaxHeadSpeedResult(message='', head_speed=1.25, handle_index=3, time=11.6)
"""

from dataclasses import dataclass, fields
import typing

import numpy as np

from .errors import DragonError

__all__ = ['Arc', 'CoilInLimitResult', 'FirstContactResult', 'GetStateResult',
           'MaxHeadSpeedResult', 'PathHeadSpeedResult', 'PlanTurnaroundResult', 'Poses',
           'SearchPitchResult', 'SetPathResult', 'State', 'StateTable', 'TurnaroundFeedback',
           'array', 'feedback_of', 'result_of', 'stamp_seconds', 'state_of']


def array(values, dtype=float, shape=None):
    """Return ``values`` as read-only numpy values, reshaped to ``shape`` if given."""
    out = np.array(values, dtype=dtype)
    if shape is not None:
        out = out.reshape(shape)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class State:
    """
    The dragon at one scenario time (a ``dragon_msgs/DragonState``).

    ``positions`` (H, 2) m and ``yaw`` (H,) rad of each handle (the yaw of the bench that
    starts there); ``velocities`` (H, 2) m/s, ``speeds`` (H,) m/s; ``segments`` (H,) the path
    piece of each handle; ``scenario_time`` s; ``stamp_s`` the header stamp (s).
    """

    scenario_time: float
    stamp_s: float
    frame_id: str
    positions: np.ndarray
    yaw: np.ndarray
    velocities: np.ndarray
    speeds: np.ndarray
    segments: np.ndarray


def state_of(msg):
    """Return the ``State`` of a ``dragon_msgs/DragonState`` message."""
    poses = [(p.position.x, p.position.y, p.orientation.z, p.orientation.w)
             for p in msg.handles]
    poses = np.array(poses, dtype=float).reshape(-1, 4)
    return State(
        scenario_time=float(msg.scenario_time),
        stamp_s=stamp_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec),
        frame_id=msg.header.frame_id,
        positions=array(poses[:, :2]),
        # A rotation about z only: q = (0, 0, sin(yaw / 2), cos(yaw / 2)).
        yaw=array(2.0 * np.arctan2(poses[:, 2], poses[:, 3])),
        velocities=array([(v.x, v.y) for v in msg.velocities], shape=(-1, 2)),
        speeds=array(msg.speeds),
        segments=array(msg.segments, dtype=np.uint8))


@dataclass(frozen=True)
class Arc:
    """One arc of a turnaround: ``center`` (2,) m, ``radius`` m, angles rad, ``length`` m."""

    center: np.ndarray
    radius: float
    start_angle: float
    sweep_angle: float
    length: float


def _arc_of(msg):
    return Arc(center=array((msg.center.x, msg.center.y)), radius=float(msg.radius),
               start_angle=float(msg.start_angle), sweep_angle=float(msg.sweep_angle),
               length=float(msg.length))


@dataclass(frozen=True)
class CoilInLimitResult:
    """
    First contact while coiling in: ``time`` s, benches ``bench_a`` < ``bench_b``, state.

    ``contact`` false: none before the head reaches the spiral centre (the message says when).
    """

    message: str
    contact: bool
    time: float
    bench_a: int
    bench_b: int
    state: State


@dataclass(frozen=True)
class SearchPitchResult:
    """The minimal pitch (m), iterations, evaluations and each bracket's ends (m)."""

    message: str
    pitch: float
    iterations: int
    evaluations: int
    history_lower: np.ndarray
    history_upper: np.ndarray


@dataclass(frozen=True)
class PlanTurnaroundResult:
    """The turnaround's arcs, their ``total_length`` (m), and each generation's best (m)."""

    message: str
    arcs: typing.Tuple[Arc, ...]
    total_length: float
    collision_free: bool
    best_fitness: np.ndarray


@dataclass(frozen=True)
class MaxHeadSpeedResult:
    """The largest head speed (m/s); the handle that reaches the limit, and when (s)."""

    message: str
    head_speed: float
    handle_index: int
    time: float


@dataclass(frozen=True)
class FirstContactResult:
    """Whether two benches touch on a path; when (s from its start) and which pair."""

    message: str
    contact: bool
    time: float
    bench_a: int
    bench_b: int


@dataclass(frozen=True)
class PathHeadSpeedResult:
    """The largest head speed (m/s) on a path; the limiting handle; the head's place (m)."""

    message: str
    head_speed: float
    handle_index: int
    head_s: float


@dataclass(frozen=True)
class GetStateResult:
    """One ``State`` per requested time, in order."""

    message: str
    states: typing.Tuple[State, ...]


@dataclass(frozen=True)
class StateTable:
    """
    A whole table: ``times`` (T,) s; (H, T) arrays, row k = handle k, column j = times[j].

    ``x``, ``y`` m; ``yaw`` rad; ``vx``, ``vy``, ``speed`` m/s; ``segments`` path pieces.
    """

    message: str
    times: np.ndarray
    handle_count: int
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    speed: np.ndarray
    segments: np.ndarray

    @property
    def positions(self):
        """Return the handle positions as one (H, T, 2) array (m)."""
        return np.stack((self.x, self.y), axis=-1)


@dataclass(frozen=True)
class SetPathResult:
    """The accepted path's ``length`` (m) and the time the head takes along it (s)."""

    message: str
    length: float
    duration: float


@dataclass(frozen=True)
class TurnaroundFeedback:
    """One generation of the turnaround GA: its number, best length (m) and fitness (m)."""

    generation: int
    best_length: float
    best_fitness: float


class Poses(typing.NamedTuple):
    """The latest ``handle_poses`` frame: ``positions`` (H, 2) m and its stamp (s)."""

    positions: np.ndarray
    stamp_s: float


_CLASSES = {'coil_in_limit': CoilInLimitResult, 'search_pitch': SearchPitchResult,
            'plan_turnaround': PlanTurnaroundResult, 'max_head_speed': MaxHeadSpeedResult,
            'first_contact': FirstContactResult, 'path_head_speed': PathHeadSpeedResult,
            'get_state': GetStateResult, 'set_path': SetPathResult,
            'plan_turnaround_action': PlanTurnaroundResult}
_CONVERT = {float: float, int: int, bool: bool, str: str, np.ndarray: array, State: state_of,
            typing.Tuple[Arc, ...]: lambda v: tuple(_arc_of(a) for a in v),
            typing.Tuple[State, ...]: lambda v: tuple(state_of(s) for s in v)}


def result_of(name, response):
    """Return the result of service ``name`` for a successful ``response`` (its fields)."""
    if name == 'get_state_table':
        return _table_of(response)
    cls = _CLASSES[name]
    hints = typing.get_type_hints(cls)
    return cls(**{f.name: _CONVERT[hints[f.name]](getattr(response, f.name))
                  for f in fields(cls)})


def _table_of(response):
    """Return the ``StateTable`` of a GetStateTable response (handle-major H * T arrays)."""
    count, times = int(response.handle_count), array(response.times)
    columns = {}
    for name, dtype in (('x', float), ('y', float), ('yaw', float), ('vx', float),
                        ('vy', float), ('speed', float), ('segments', np.uint8)):
        values = getattr(response, name)
        if len(values) != count * times.size:
            raise DragonError('the answer holds %d %s values, not %d handles x %d times'
                              % (len(values), name, count, times.size), 'get_state_table')
        columns[name] = array(values, dtype, (count, times.size))
    return StateTable(message=response.message, times=times, handle_count=count, **columns)


def feedback_of(msg):
    """Return the ``TurnaroundFeedback`` of an OptimizeTurnaround feedback message."""
    return TurnaroundFeedback(int(msg.generation), float(msg.best_length),
                              float(msg.best_fitness))


def stamp_seconds(sec, nanosec):
    """Return a header stamp (``sec``, ``nanosec``) as float seconds."""
    return sec + 1e-9 * nanosec
