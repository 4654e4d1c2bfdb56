"""
The cooperative stop: stop checks per thread, nesting, and the kinematics loops that poll them.

A stop is judged by the exception the computation raises (``Interrupted`` with the reason given),
never by the clock: a check counts its polls, and a stop requested from another thread while the
computation is inside it must end that computation at that poll (tests/stop_checks.py).
"""

import threading

from dragon_kinematics.chain import place_chain
from dragon_kinematics.interrupt import checkpoint, Interrupted, stop_requested, stop_when
from dragon_kinematics.interrupt import StopToken
from dragon_kinematics.roots import bounded_minimum, bracketed_root
from dragon_kinematics.scenarios import turnaround
import numpy as np
import pytest
from stop_checks import assert_stoppable, LIVENESS_S


def test_no_check_installed_means_no_stop():
    checkpoint()
    assert not stop_requested()


def test_a_check_is_local_to_its_thread():
    seen = {}
    with stop_when(lambda: True, 'here only'):
        assert stop_requested()
        worker = threading.Thread(target=lambda: seen.update(other=stop_requested()))
        worker.start()
        worker.join(LIVENESS_S)
    assert seen == {'other': False} and not stop_requested()


def test_nested_checks_name_the_scope_that_fired():
    outer_token = StopToken()
    with stop_when(outer_token) as outer:
        with stop_when(lambda: False, 'inner') as inner:
            checkpoint()
            outer_token.request('outer stop')
            with pytest.raises(Interrupted) as caught:
                checkpoint()
    assert caught.value.scope is outer and caught.value.scope is not inner
    assert caught.value.reason == 'outer stop'


def test_interrupted_is_no_value_error():
    """The cores' ``except ValueError`` (ChainError) around a placement must not swallow it."""
    assert not issubclass(Interrupted, ValueError)


def test_a_long_placement_stops_between_its_chunks():
    """5000 times: five chunks of the bounded-memory placement, a checkpoint before each."""
    scenario = turnaround(head_speed=1.0)
    links = scenario.geometry.link_lengths()
    head = scenario.head_s(np.linspace(-50.0, 50.0, 5000))
    assert_stoppable(lambda: place_chain(scenario.route, head, links), 5)


def test_the_scalar_searches_stop_at_their_steps():
    assert_stoppable(lambda: bracketed_root(lambda x: x ** 3 - 2.0, 0.0, 2.0, 1e-14), 5)
    assert_stoppable(lambda: bounded_minimum(lambda x: (x - 0.3) ** 2, 0.0, 2.0, 1e-12), 5)
