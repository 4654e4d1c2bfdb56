"""Scenarios: factories, ChainState contract (shapes, units, yaw definition) and bad input."""

import math

from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError
from dragon_kinematics.scenarios import coil_in, turnaround
from dragon_kinematics.turnaround_shape import TurnaroundShape
import numpy as np
import pytest


def test_coil_in_defaults_and_start():
    sc = coil_in()
    assert sc.name == 'coil_in' and sc.turnaround is None
    assert sc.t_default == (0.0, 300.0) and sc.pitch == 0.55 and sc.head_speed == 1.0
    assert sc.geometry == BenchGeometry()
    st = sc.state(0.0)
    assert np.allclose(st.positions[0, 0], [8.8, 0.0], atol=1e-12)
    # clockwise on the +x axis: moving towards -y, slightly inward
    theta = 32 * math.pi
    expected = -np.array([1.0, theta]) / math.hypot(1.0, theta)
    assert np.allclose(st.velocities[0, 0], expected, atol=1e-14)
    assert np.all(st.segments == 0)            # one piece: the spiral


def test_state_contract():
    sc = coil_in()
    times = np.arange(0.0, 301.0, 50.0)
    st = sc.state(times)
    h, t = 224, times.size
    assert st.times.shape == (t,) and np.all(st.times == times)
    assert st.s.shape == (h, t) and st.positions.shape == (h, t, 2)
    assert st.velocities.shape == (h, t, 2) and st.speeds.shape == (h, t)
    assert st.segments.shape == (h, t) and st.segments.dtype == np.uint8
    assert st.bench_yaw.shape == (h - 1, t)
    assert np.all(st.speeds >= 0.0)
    assert np.allclose(np.linalg.norm(st.velocities, axis=-1), st.speeds, atol=1e-14)
    assert np.allclose(st.s[0], sc.head_s(times))
    assert np.allclose(st.s[0] - st.s[0, 0], times, rtol=0, atol=1e-12)
    chord = np.linalg.norm(st.positions[:-1] - st.positions[1:], axis=-1)
    assert np.allclose(chord, sc.geometry.link_lengths()[:, None], rtol=0, atol=1e-12)
    # yaw of bench k points from its rear handle k+1 to its front handle k
    heading = np.stack((np.cos(st.bench_yaw), np.sin(st.bench_yaw)), axis=-1)
    assert np.allclose(heading * chord[..., None], st.positions[:-1] - st.positions[1:],
                       atol=1e-12)
    assert np.all(np.abs(st.bench_yaw) <= math.pi)


def test_head_speed_scales_time():
    slow, fast = coil_in(head_speed=1.0), coil_in(head_speed=2.0)
    a = slow.state(np.array([100.0, 240.0]))
    b = fast.state(np.array([50.0, 120.0]))
    assert np.allclose(a.positions, b.positions, atol=1e-12)
    assert np.allclose(2.0 * a.speeds, b.speeds, atol=1e-12)


def test_turnaround_defaults_and_segments():
    sc = turnaround()
    assert sc.name == 'turnaround' and sc.t_default == (-100.0, 100.0) and sc.pitch == 1.7
    curve = sc.turnaround
    assert curve is not None
    st = sc.state(np.array([-1.0, 0.0, 1.0, curve.arcs[0].length + 0.5,
                            curve.total_length + 0.5]))
    assert np.allclose(st.positions[0, 1], curve.entry_point, atol=1e-12)
    # the pieces in order: coil-in 0, the arcs 1 and 2, coil-out 3
    assert list(st.segments[0]) == [0, 1, 1, 2, 3]


def test_turnaround_ratio_changes_arcs_not_length():
    a, b = turnaround(radius_ratio=2.0), turnaround(radius_ratio=1.0)
    assert a.turnaround.total_length == pytest.approx(b.turnaround.total_length, abs=1e-12)
    assert a.turnaround.arcs[0].radius != pytest.approx(b.turnaround.arcs[0].radius)
    st = b.state(np.array([-100.0, 0.0, 100.0]))
    assert np.all(np.isfinite(st.positions))


def test_a_three_arc_turnaround_has_five_pieces_and_keeps_its_length():
    shape = TurnaroundShape(4.5, (2.0, 3.0))
    sc = turnaround(shape=shape)
    assert len(sc.turnaround.arcs) == 3
    ends = np.cumsum([0.0] + [arc.length for arc in sc.turnaround.arcs])
    st = sc.state(ends[:-1] + 0.1)
    assert st.segments[0].tolist() == [1, 2, 3]
    assert st.segments[0, 0] == 1 and sc.route.pieces == 5
    assert isinstance(ChainError('x'), ValueError)


@pytest.mark.parametrize('make', [
    lambda: coil_in(pitch=0.0), lambda: coil_in(pitch=math.nan), lambda: coil_in(head_speed=-1),
    lambda: coil_in(theta0=-1.0), lambda: coil_in(geometry=BenchGeometry(n_benches=0)),
    lambda: turnaround(turnaround_radius=0.0), lambda: turnaround(radius_ratio=-1.0),
    lambda: turnaround(head_speed=math.inf), lambda: coil_in().state(np.array([math.nan])),
    lambda: coil_in().state(np.array([])), lambda: coil_in().head_s(math.inf),
])
def test_bad_input_raises_value_error(make):
    with pytest.raises(ValueError):
        make()
