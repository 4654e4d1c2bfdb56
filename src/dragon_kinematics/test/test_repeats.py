"""The chain repeats itself: checked on the kinematics alone (``dragon_kinematics.repeats``)."""

from dragon_kinematics.repeats import repeat_time
from dragon_kinematics.scenarios import coil_in, turnaround
import numpy as np
import pytest
from scipy.optimize import brentq


@pytest.mark.parametrize('scenario, t, i', [
    (coil_in(), 300.0, 2), (coil_in(), 411.0, 57), (coil_in(), 100.0, 221),
    (turnaround(), 8.0, 2), (turnaround(), 2.0, 30), (turnaround(), 40.0, 120)])
def test_benches_behind_bench_one_repeat_earlier_configurations(scenario, t, i):
    # When handle i - 1 was where handle i is now, everything behind it was where everything
    # behind i is now (brentq on the handles' arc lengths finds that earlier moment).
    now = scenario.state(np.array([t]))
    s_i = now.s[i, 0]
    t_star = brentq(lambda u: scenario.state(np.array([u])).s[i - 1, 0] - s_i, t - 5.0, t,
                    xtol=1e-13)
    then = scenario.state(np.array([t_star]))
    assert t_star < t
    assert np.allclose(then.positions[i - 1:-1, 0], now.positions[i:, 0], atol=1e-9, rtol=0)


@pytest.mark.parametrize('scenario, t_start', [(coil_in(), 0.0), (coil_in(), 400.0),
                                               (turnaround(), -3.0), (turnaround(), 5.0)])
def test_repeat_time_is_when_every_handle_has_moved_up_one_place(scenario, t_start):
    t_repeat = repeat_time(scenario, t_start, t_start + 50.0)
    s0 = scenario.state(np.array([t_start])).s[:, 0]
    s1 = scenario.state(np.array([t_repeat])).s[:, 0]
    early = scenario.state(np.array([t_repeat - 0.1])).s[:, 0]
    assert np.all(s1[2:] >= s0[1:-1])
    assert np.any(early[2:] < s0[1:-1])
    assert repeat_time(scenario, t_start, t_start + 0.5) == t_start + 0.5
