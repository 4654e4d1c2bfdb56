"""
The client's surface without a graph: methods against the interfaces, requests, results.

Each ``DragonClient`` method must take exactly its request's fields (read from the generated
interfaces, so a field added to a ``.srv`` and not to the client fails here); keyword values
become requests as documented; answers become frozen results whose arrays follow the layouts
the ``.srv`` files define (handle-major tables: handle k at time j is at k * T + j).
"""

from dataclasses import FrozenInstanceError
import doctest
import importlib
import inspect
import math

from dragon_client import DragonClient, DragonError
from dragon_client.requests import path_of, piece_of, request_of
from dragon_client.results import result_of, state_of
from dragon_ros.graph_names import ACTIONS, SERVICES
import numpy as np
import pytest

MODULES = ('calls', 'client', 'errors', 'following', 'goals', 'hosts', 'requests', 'results')
CALL_OPTIONS = {'timeout_s', 'feedback'}


def _interface(full_name):
    package, kind, name = full_name.split('/')
    return getattr(importlib.import_module('%s.%s' % (package, kind)), name)


@pytest.mark.parametrize('name,fields', [
    (s.name.rsplit('/', 1)[-1], _interface(s.srvtype).Request) for s in SERVICES] + [
    (a.name.rsplit('/', 1)[-1], _interface(a.actiontype).Goal) for a in ACTIONS])
def test_each_method_takes_exactly_its_requests_fields(name, fields):
    method = getattr(DragonClient, name)
    parameters = inspect.signature(method).parameters
    keywords = {p for p, v in parameters.items() if v.kind == v.KEYWORD_ONLY}
    assert keywords - CALL_OPTIONS == set(fields.get_fields_and_field_types()), name
    assert 'timeout_s' in keywords and method.__doc__


def test_keyword_values_become_the_request():
    from dragon_msgs.msg import PathPiece
    from dragon_msgs.srv import FirstContact, PlanTurnaround
    plan = request_of(PlanTurnaround.Request, {'radius_ratios': [1.5, 2], 'population': 7,
                                               'pitch': 2})
    assert list(plan.radius_ratios) == [1.5, 2.0] and plan.population == 7 and plan.pitch == 2.0
    first = request_of(FirstContact.Request, {'path': np.array([[0, 0], [3, 4]]), 'pieces': [
        {'kind': 'spiral', 'center': (1, 2), 'pitch': 0.5, 'theta_start': 10.0}]})
    assert [(p.pose.position.x, p.pose.position.y) for p in first.path.poses] == [
        (0.0, 0.0), (3.0, 4.0)]
    assert all(p.pose.orientation.w == 1.0 for p in first.path.poses)
    piece = first.pieces[0]
    assert (piece.kind, piece.center.x, piece.center.y, piece.pitch, piece.theta_start) == (
        PathPiece.SPIRAL, 1.0, 2.0, 0.5, 10.0)
    path = path_of([(1, 1), (2, 2)])
    assert path_of(path) is path and piece_of(piece) is piece
    assert path_of(None).poses == [] and path.header.frame_id == 'dragon'


@pytest.mark.parametrize('fields,word', [
    ({'population': -1}, "'population'"),
    ({'population': 2 ** 32}, "'population'"),
    ({'population': 2.5}, "'population'"),
    ({'pitch': 'steep'}, "'pitch'"),
])
def test_a_value_a_field_cannot_hold_is_a_value_error_naming_it(fields, word):
    from dragon_msgs.srv import PlanTurnaround
    with pytest.raises(ValueError, match=word):
        request_of(PlanTurnaround.Request, fields)


def test_bad_paths_pieces_and_names_are_refused_with_the_reason():
    from dragon_msgs.srv import FirstContact
    with pytest.raises(ValueError, match=r'\(N, 2\)'):
        path_of(np.zeros((4, 3)))
    with pytest.raises(ValueError, match='kind must be one of line, arc, spiral'):
        piece_of({'kind': 'helix'})
    with pytest.raises(ValueError, match='radiu are not PathPiece fields'):
        piece_of({'kind': 'arc', 'radiu': 3.0})
    with pytest.raises(TypeError, match="no field 'speed'"):
        request_of(FirstContact.Request, {'speed': 1.0})


def test_a_table_is_read_handle_major_into_h_by_t_arrays():
    from dragon_msgs.srv import GetStateTable
    handles, times = 4, 3
    layout = np.arange(handles * times, dtype=float)   # the value is its own flat index
    answer = GetStateTable.Response(success=True, times=[0.0, 1.0, 2.0], handle_count=handles,
                                    x=layout, y=-layout, yaw=layout, vx=layout, vy=layout,
                                    speed=layout, segments=[k % 256 for k in range(12)])
    table = result_of('get_state_table', answer)
    for k in range(handles):
        for j in range(times):
            assert table.x[k, j] == k * times + j and table.y[k, j] == -(k * times + j)
    assert table.positions.shape == (handles, times, 2) and table.segments.dtype == np.uint8
    with pytest.raises(ValueError):
        table.x[0, 0] = 1.0   # read-only
    with pytest.raises(FrozenInstanceError):
        table.times = None
    answer.x = layout[:-1]
    with pytest.raises(DragonError, match='11 x values, not 4 handles x 3 times'):
        result_of('get_state_table', answer)


def test_a_state_gives_positions_and_the_yaw_of_its_quaternions():
    from dragon_msgs.msg import DragonState
    from geometry_msgs.msg import Pose, Vector3
    yaws = [0.0, 1.0, -2.5, math.pi - 1e-9]
    msg = DragonState(scenario_time=3.5)
    for k, yaw in enumerate(yaws):
        pose = Pose()
        pose.position.x, pose.position.y = float(k), 2.0 * k
        pose.orientation.z, pose.orientation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        msg.handles.append(pose)
        msg.velocities.append(Vector3(x=1.0, y=float(k)))
    msg.speeds, msg.segments = [1.0] * 4, [0, 1, 2, 3]
    state = state_of(msg)
    np.testing.assert_allclose(state.positions, [[k, 2.0 * k] for k in range(4)])
    np.testing.assert_allclose(state.yaw, yaws, atol=1e-12)
    assert state.velocities.shape == (4, 2) and state.scenario_time == 3.5


@pytest.mark.parametrize('module', MODULES)
def test_doctests_pass(module):
    result = doctest.testmod(importlib.import_module('dragon_client.' + module))
    assert result.failed == 0
