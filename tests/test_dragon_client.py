"""
dragon_client from another stack: the installed graph as processes, the client in a process too.

A kinematics and a planner node run under /client_test (``RosProcess``); ``client_probe.py``
(another process, as a robot stack would be) calls every service and the action through
``DragonClient`` and prints what it got. The values are checked against computations made
here: the coil-in limit against its 40-digit mpmath root, the pitch and the head speed against
the independent chains of test_dragon_answer, handle positions against the closed-form
Archimedean spiral (arc length, handle spacing), the yaw against the handles' own geometry, a
path's contact against shapely benches of the suite's own placement, the S-curve against its
closed form. Refusals must carry the node's message naming the field; a lost first answer
(``lossy_server.py``) is sent again, an answered client never resends; a call from inside a
callback that only its own thread could complete, or to a planner killed mid-call, raises
DragonError instead of hanging.
"""

import json
import math
import os
import signal

from graph_helpers import RosProcess, wait_for
from liveness import liveness_s
import numpy as np
from polyline_reference import place_on_polyline
import pytest
from reliability_helpers import expected_links, links_of, record_figure
from shapely_benches import touching_pairs
from test_dragon_answer import COIL_IN_LIMIT_S, MAX_HEAD_SPEED_M_S, MIN_PITCH_M
from test_planner_budgets import contest_length

pytestmark = pytest.mark.graph

NS = '/client_test'
HERE = os.path.dirname(os.path.abspath(__file__))
PROBE = os.path.join(HERE, 'client_probe.py')
PITCH_M = 0.55
THETA0_RAD = 32.0 * math.pi
B_M = PITCH_M / (2.0 * math.pi)   # r = b theta


def probe(scenario, namespace, timeout, until=None):
    """Run client_probe.py; return (exit code, {check: values}, output)."""
    proc = RosProcess.script(PROBE, scenario, namespace)
    if until is not None:
        until(proc)
    code, output = proc.wait(timeout)
    checks = {}
    for line in output.splitlines():
        if line.startswith('{'):
            entry = json.loads(line)
            checks[entry.pop('check')] = entry
    return code, checks, output


@pytest.fixture(scope='module')
def answers():
    """Start a kinematics and a planner under NS; run the probe's ``values`` against them."""
    nodes = [RosProcess('dragon_planner', 'planner_node', namespace=NS),
             RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'discovery_hold_s:=0.0',
                        '-p', 'publish_rate_hz:=20.0', namespace=NS)]
    try:
        code, checks, output = probe('values', NS, liveness_s(6.0))
        assert code == 0, output[-4000:]
        yield checks
    finally:
        for node in nodes:
            node.stop()


def spiral_arc(theta):
    """Return the arc length (m) of r = b theta from 0 to ``theta`` (closed form)."""
    return 0.5 * B_M * (theta * math.sqrt(1.0 + theta * theta) + math.asinh(theta))


def head_at(t, speed=1.0):
    """Return the head's (x, y) m at coil-in time ``t`` s (arc length solved by bisection)."""
    target = spiral_arc(THETA0_RAD) - speed * t
    low, high = 0.0, THETA0_RAD
    for _ in range(200):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if spiral_arc(mid) < target else (low, mid)
    theta = 0.5 * (low + high)
    return B_M * theta * np.array([math.cos(theta), math.sin(theta)])


def assert_on_the_spiral(positions):
    """Check every handle is on r = b theta (angle = radius / b mod 2 pi), one link apart."""
    positions = np.asarray(positions)
    theta = np.hypot(positions[:, 0], positions[:, 1]) / B_M
    np.testing.assert_allclose(positions, B_M * theta[:, None] * np.column_stack(
        (np.cos(theta), np.sin(theta))), atol=1e-9)
    np.testing.assert_allclose(links_of(positions), expected_links(), atol=1e-9)


def test_coil_in_limit_is_the_mpmath_first_contact(answers):
    got = answers['coil_in_limit']
    assert abs(got['time'] - COIL_IN_LIMIT_S) <= 1e-6, got['time']
    assert (got['bench_a'], got['bench_b']) == (0, 8)   # the head bench touches bench 8
    positions = np.array(got['positions'])
    assert positions.shape == (224, 2)
    np.testing.assert_allclose(positions[0], head_at(COIL_IN_LIMIT_S), atol=1e-6)
    assert_on_the_spiral(positions)
    record_figure('client: first answer (coil_in_limit) after the client started (s)',
                  '%.2f' % got['since_start'])
    record_figure('client: copies resent in the values run', sum(
        resent for _, resent in answers['stats']['stats'].values()))


def test_no_contact_is_a_result_not_an_error(answers):
    """Pitch 10 m: the spiral's turns lie 10 m apart, 33 bench widths: an answer, no contact."""
    got = answers['no_contact']
    assert 'error' not in got and got['contact'] is False, got
    assert 'no contact before the head reaches the spiral centre' in got['message']


def test_refusals_carry_the_nodes_message_naming_the_field(answers):
    refused = answers['refused']
    assert refused['error'] == 'DragonError' and refused['service'] == 'coil_in_limit'
    # The range of the field as CoilInLimit.srv documents it, and the value given.
    assert 'pitch' in refused['message'] and '[0.05, 10] m' in refused['message']
    assert '-1' in refused['message'], refused['message']
    many = answers['too_many_times']
    assert many['error'] == 'DragonError' and many['service'] == 'get_state'
    assert 'at most 20 times' in many['message'], many['message']   # GetState.srv's limit


def test_search_pitch_and_max_head_speed_are_the_independent_answers(answers):
    pitch = answers['search_pitch']
    assert '%.6f' % pitch['pitch'] == '%.6f' % MIN_PITCH_M
    lower, upper = pitch['lower'][-1], pitch['upper'][-1]   # the final bracket holds it
    assert lower < MIN_PITCH_M + 1e-7 and upper > MIN_PITCH_M - 1e-7, (lower, upper)
    speed = answers['max_head_speed']
    assert abs(speed['head_speed'] - MAX_HEAD_SPEED_M_S) <= 1e-6 and speed['handle_index'] == 3


def test_tables_and_states_are_handle_arrays_on_the_spiral(answers):
    table = answers['get_state_table']
    assert table['shape'] == [224, 3, 2] and table['times'] == [0.0, 1.0, 2.5]
    x, y = np.array(table['x']), np.array(table['y'])
    np.testing.assert_allclose((x[0, 0], y[0, 0]), (PITCH_M * 16.0, 0.0), atol=1e-12)
    for j, t in enumerate(table['times']):
        np.testing.assert_allclose((x[0, j], y[0, j]), head_at(t), atol=1e-9)
        assert_on_the_spiral(np.column_stack((x[:, j], y[:, j])))
    state = answers['get_state']
    positions = np.array(state['positions'])
    assert state['time'] == 2.5 and positions.shape == (224, 2)
    np.testing.assert_allclose(positions, np.column_stack((x[:, 2], y[:, 2])), atol=1e-12)
    # The yaw of bench k points from its rear handle (k + 1) to its front handle (k).
    forward = positions[:-1] - positions[1:]
    yaw = np.array(state['yaw'])
    np.testing.assert_allclose(np.cos(yaw[:-1]), forward[:, 0] / np.hypot(*forward.T),
                               atol=1e-9)
    np.testing.assert_allclose(np.sin(yaw[:-1]), forward[:, 1] / np.hypot(*forward.T),
                               atol=1e-9)


def test_a_path_of_our_own_goes_in_as_points_and_comes_back_as_poses(answers):
    from dragon_kinematics.bench import BenchGeometry
    from client_probe import LOOP
    contact = answers['first_contact']
    assert contact['contact'] and contact['bench_a'] < contact['bench_b']
    geometry = BenchGeometry()
    links = geometry.link_lengths()

    def pairs(t):
        return touching_pairs(place_on_polyline(LOOP, t, links)[0], geometry)
    assert pairs(contact['time'] - 1e-3) == []
    assert (contact['bench_a'], contact['bench_b']) in pairs(contact['time'] + 1e-3)
    # On a straight line every handle moves at the head's speed: the limit itself.
    assert abs(answers['path_head_speed']['head_speed'] - 2.0) <= 2e-6
    assert answers['set_path'] == {'seconds': answers['set_path']['seconds'],
                                   'length': 200.0, 'duration': 40.0}   # 200 m at 5 m/s
    for name, axis in (('on_line', 0), ('published', 1)):
        positions = answers[name]['positions']
        assert positions is not None, '%s: no frame on the path' % name
        along = np.array(positions)[:, axis]
        assert np.all(np.diff(along) < 0), name   # lined up behind the head
        np.testing.assert_allclose(-np.diff(along), expected_links(), atol=1e-9)


def test_the_turnaround_action_gives_feedback_a_result_and_cancels(answers):
    done = answers['action']
    assert abs(done['total_length'] - contest_length()) <= 1e-6
    r1, r2 = done['radii']
    assert math.isclose(r1, 2.0 * r2, rel_tol=1e-9) and done['feedback'] >= 1
    cancel = answers['cancel']
    assert cancel['error'] == 'DragonCanceled' and cancel['accepted'], cancel
    assert cancel['message'].startswith('canceled; best so far'), cancel['message']
    assert cancel['generations'] == sorted(set(cancel['generations']))
    assert cancel['best_arcs'] == 2 and cancel['best_generations'] < 1000


def test_a_lost_first_answer_is_sent_again_and_an_answered_client_never_resends():
    namespace = '/client_lossy'
    server = RosProcess.script(os.path.join(HERE, 'lossy_server.py'), namespace, '1', '3')
    try:
        assert wait_for(lambda: 'serving' in server.output(), liveness_s(0.3)), \
            server.output()
        code, checks, output = probe('lossy', namespace, liveness_s(1.0))
    finally:
        server.stop()
    assert code == 0, output
    # Request 1 was served but its answer dropped; the copy (request 2) was answered.
    assert checks['first']['time'] == 2.0, checks
    # After an answer no copy is ever sent: request 3's dropped answer is a timeout.
    second = checks['second']
    assert second['error'] == 'DragonTimeout', second
    assert 3.0 <= second['seconds'] < 3.0 + liveness_s(0.05), second
    assert checks['third']['time'] == 4.0
    assert checks['stats']['stats']['coil_in_limit'] == [4, 1]
    seen = [line for line in server.output().splitlines() if line.startswith('request')]
    assert seen == ['request 1: dropped', 'request 2: answered', 'request 3: dropped',
                    'request 4: answered'], seen


def test_the_callers_node_is_completed_by_the_callers_executor():
    namespace = '/client_caller'
    planner = RosProcess('dragon_planner', 'planner_node', namespace=namespace)
    try:
        code, checks, output = probe('caller_node', namespace, liveness_s(2.0))
    finally:
        planner.stop()
    assert code == 0, output
    assert abs(checks['from_main_thread']['time'] - COIL_IN_LIMIT_S) <= 1e-6
    assert checks['executor'] == {'still_ours': True, 'client_node': 'my_stack'}
    # Inside a callback of a single-threaded executor the call can never be answered: said
    # (the executor runs none of the client's work) well before the call's own 60 s bound.
    inside = checks['inside_callback']
    assert inside['error'] == 'DragonUnavailable', inside
    assert 'ran no work of the client' in inside['message'] and inside['seconds'] < 60.0


@pytest.mark.parametrize('how', [signal.SIGINT, signal.SIGKILL], ids=['sigint', 'sigkill'])
def test_a_planner_stopped_mid_call_raises_dragon_error_not_a_hang(how):
    """SIGINT: the planner answers that it is shutting down; kill -9: DDS's lease (20 s)."""
    namespace = '/client_killed_%s' % how.name.lower()
    planner = RosProcess('dragon_planner', 'planner_node', namespace=namespace)

    def kill_when_ready(proc):
        assert wait_for(lambda: '"ready"' in proc.output(), liveness_s(1.0)), proc.output()
        wait_for(lambda: False, 1.0)   # the search is running on the planner
        planner.popen.send_signal(how)
    try:
        code, checks, output = probe('killed', namespace, liveness_s(1.0) + 20.0,
                                     kill_when_ready)
    finally:
        planner.stop()
    assert code == 0, output
    killed = checks['killed']
    assert killed['error'] in ('DragonError', 'DragonUnavailable'), killed
    if how == signal.SIGKILL:
        assert killed['error'] == 'DragonUnavailable' and 'went away' in killed['message']
    record_figure('client: planner %s mid-call, DragonError after (s)' % how.name,
                  '%.1f' % killed['seconds'])
