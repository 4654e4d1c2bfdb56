"""
The kinematics node's state services have a budget: times x handles, refused up front.

A long chain (the ``n_benches`` parameter allows 10,000 benches) made a 301-time table a request
for 1.5 million handle placements and their messages: seconds on the node's executor and
hundreds of MB. The installed node runs as a process; its peak RSS (VmHWM) is read from /proc.
Expected values are closed forms: consecutive handles one link apart (2.86 m behind the head,
1.65 m after that), the head at (8.8, 0) at t = 0.
"""

from graph_helpers import call_service, RosProcess, wait_for_node
from liveness import liveness_s
import numpy as np
import pytest
from reliability_helpers import record_figure
from test_planner_budgets import peak_rss_mib

pytestmark = pytest.mark.graph

N_BENCHES = 5000
# The node's peak with 5000 benches is ~90 MiB here; answering the two requests refused below
# took it to 400 MiB before the budget (20 DragonStates alone, where a fast machine answers
# them: ~150 MiB, 135 MiB measured at 4000 benches).
PEAK_RSS_MIB = 250


@pytest.fixture(scope='module')
def kinematics():
    proc = RosProcess('dragon_kinematics', 'kinematics_node', '-p', 'n_benches:=%d' % N_BENCHES,
                      '-p', 'publish_rate_hz:=1.0', namespace='/budget')
    yield proc
    code, _, output = proc.interrupt()
    assert code == 0, output


@pytest.fixture
def client(kinematics, ros_node):
    node, executor = ros_node
    assert wait_for_node(node, 'kinematics', namespace='/budget', timeout=liveness_s(0.5),
                         executor=executor), kinematics.output()
    return node, executor


def _call(client, srv_type, name, request):
    node, executor = client
    cli = node.create_client(srv_type, '/budget/kinematics/' + name)
    try:
        response = call_service(node, executor, cli, request, timeout=liveness_s(1.0))
    finally:
        node.destroy_client(cli)
    assert response is not None, 'no answer from ' + name
    return response


def _assert_chain_at_start(x, y):
    """Assert the chain at t = 0 (closed form): head at (8.8, 0), handles one link apart."""
    assert abs(x[0] - 8.8) < 1e-12 and abs(y[0]) < 1e-12
    links = np.hypot(np.diff(x), np.diff(y))
    assert abs(links[0] - 2.86) < 1e-9 and np.all(np.abs(links[1:] - 1.65) < 1e-9)


def test_a_table_over_the_memory_budget_is_refused_with_the_reason(client, kinematics):
    """301 x 5001 x (240 + 170) B = 617 MB > 256 MiB: refused on every machine."""
    from dragon_msgs.srv import GetStateTable
    response = _call(client, GetStateTable, 'get_state_table',
                     GetStateTable.Request(times=[float(t) for t in range(301)]))
    assert not response.success
    assert 'would need about' in response.message, response.message
    assert '301 times x %d handles' % (N_BENCHES + 1) in response.message
    assert 'n_benches' in response.message
    assert peak_rss_mib(kinematics.pid) < PEAK_RSS_MIB


def test_states_over_the_time_budget_are_refused_or_answered_within_it(client, kinematics):
    """
    20 x 5001 DragonStates count 3.0e6 placements: 2 s at the README machine's 1.5e6/s.

    The time budget (1 s) scales with the throughput the node measured, so a machine more than
    three times faster answers; then the states must be right and the memory within bounds.
    """
    from dragon_msgs.srv import GetState
    response = _call(client, GetState, 'get_state',
                     GetState.Request(times=[float(t) for t in range(20)]))
    if response.success:
        assert len(response.states) == 20
        handles = response.states[0].handles
        _assert_chain_at_start(np.array([p.position.x for p in handles]),
                               np.array([p.position.y for p in handles]))
    else:
        assert 'would need about' in response.message, response.message
        assert '20 times x %d handles' % (N_BENCHES + 1) in response.message
        assert "the state services' 1 s" in response.message and 'n_benches' in response.message
    assert peak_rss_mib(kinematics.pid) < PEAK_RSS_MIB


def test_a_request_within_the_budget_is_answered(client, kinematics):
    from dragon_msgs.srv import GetStateTable
    response = _call(client, GetStateTable, 'get_state_table',
                     GetStateTable.Request(times=[0.0, 1.0, 2.0]))
    assert response.success, response.message
    assert response.handle_count == N_BENCHES + 1
    record_figure('kinematics: peak RSS with %d benches' % N_BENCHES,
                  '%.0f MiB' % peak_rss_mib(kinematics.pid))
    _assert_chain_at_start(np.asarray(response.x).reshape(N_BENCHES + 1, 3)[:, 0],
                           np.asarray(response.y).reshape(N_BENCHES + 1, 3)[:, 0])
    assert peak_rss_mib(kinematics.pid) < PEAK_RSS_MIB
