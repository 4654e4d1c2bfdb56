"""The contest's routes: positions against spiral and arc formulas, derivatives, joints, pieces."""

import math

from dragon_kinematics import spiral
from dragon_kinematics.route import Route, SpiralSpec
from dragon_kinematics.scenarios import coil_in_route, turnaround_route
from dragon_kinematics.turnaround_shape import turnaround_curve
import mpmath as mp
import numpy as np
import pytest


@pytest.fixture(scope='module', autouse=True)
def _digits():
    """Run this module's mpmath references at 30 digits; the caller's precision comes back."""
    with mp.workdps(30):
        yield


def test_coil_in_route_positions_against_mpmath():
    route = coil_in_route(0.55)
    b = mp.mpf(0.55) / (2 * mp.pi)

    def length(t):
        return b / 2 * (t * mp.sqrt(1 + t * t) + mp.asinh(t))

    l0 = float(length(32 * mp.pi))
    s = np.array([-300.0, -1.0, 0.0, 0.5, 100.0, 400.0, 442.0]) - l0
    got = route.position(s)
    for si, gi in zip(s, got):
        theta = mp.findroot(lambda t: -length(t) - si, 60)
        ref = (b * theta * mp.cos(theta), b * theta * mp.sin(theta))
        assert abs(gi[0] - float(ref[0])) < 1e-12 and abs(gi[1] - float(ref[1])) < 1e-12
    assert np.allclose(route.position(-l0), [8.8, 0.0], atol=1e-13)
    assert route.s_min == -math.inf and route.s_max == 0.0
    assert np.allclose(route.position(0.0), [0.0, 0.0], atol=1e-12)
    assert route.pieces == 1 and not route.has_corners


@pytest.fixture(scope='module')
def turn():
    curve = turnaround_curve(1.7)
    return curve, turnaround_route(1.7, curve)


def test_turnaround_layout(turn):
    curve, route = turn
    a1, a2 = curve.arcs
    assert np.allclose(route.piece_lengths[1:3], [a1.length, a2.length], atol=1e-15)
    assert route.s_min == -math.inf and route.s_max == math.inf
    pieces = route.piece_index(np.array([-5.0, 0.0, 1.0, a1.length + 0.1, 13.7, 50.0]))
    assert pieces.tolist() == [0, 1, 1, 2, 3, 3]
    assert np.allclose(route.position(0.0), curve.entry_point, atol=1e-12)
    assert np.allclose(route.position(curve.total_length), curve.exit_point, atol=1e-12)
    # arc points lie on their circles
    on1 = route.position(np.linspace(0, a1.length, 7))
    assert np.allclose(np.linalg.norm(on1 - a1.center, axis=-1), a1.radius)
    on2 = route.position(np.linspace(a1.length, curve.total_length, 7))
    assert np.allclose(np.linalg.norm(on2 - a2.center, axis=-1), a2.radius)
    # coil-out points are reflections of the coil-in spiral, s measured from B outward
    b = 1.7 / (2 * math.pi)
    theta = spiral.unchecked_theta_from_arc_length(
        np.asarray(spiral.arc_length(curve.exit_theta, b) + 20.0), b)
    assert np.allclose(route.position(curve.total_length + 20.0), -spiral.point(theta, b),
                       atol=1e-12)


def test_tangent_and_curvature_are_derivatives(turn):
    curve, route = turn
    h = 1e-4
    samples = [(-40.0, -1), (-0.5, -1), (3.0, -1), (curve.arcs[0].length + 2.0, 1),
               (curve.total_length + 0.7, 1), (curve.total_length + 80.0, 1)]
    for s, sign in samples:
        p = route.position(np.array([s - 2 * h, s - h, s, s + h, s + 2 * h]))
        d1 = (p[0] - 8 * p[1] + 8 * p[3] - p[4]) / (12 * h)      # 4th-order differences
        d2 = (-p[0] + 16 * p[1] - 30 * p[2] + 16 * p[3] - p[4]) / (12 * h * h)
        t = route.tangent(s)
        assert np.allclose(t, d1, atol=1e-10)
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-15)
        row, p_native = route.native(np.array([s]))
        kappa = float(route.curvature_at(row, p_native)[0])
        assert kappa == pytest.approx(d1[0] * d2[1] - d1[1] * d2[0], abs=2e-6)
        assert math.copysign(1.0, kappa) == sign
    kappa = route.curvature_at(*route.native(np.array([1.0, 12.0])))
    assert kappa[0] == pytest.approx(-1.0 / curve.arcs[0].radius, rel=1e-15)
    assert kappa[1] == pytest.approx(1.0 / curve.arcs[1].radius, rel=1e-15)


def test_joints_are_g1(turn):
    curve, route = turn
    eps = 1e-9
    assert not route.has_corners
    for s in (0.0, curve.arcs[0].length, curve.total_length):
        left, right = route.position(s - eps), route.position(s + eps)
        assert np.linalg.norm(left - right) < 3 * eps
        assert np.allclose(route.tangent(s - eps), route.tangent(s + eps), atol=1e-8)


def test_native_round_trip(turn):
    _, route = turn
    s = np.array([[-200.0, -1e-3, 0.0], [4.0, 11.0, 13.0], [13.7, 30.0, 400.0]])
    row, p = route.native(s)
    assert np.allclose(route.s_of(row, p), s, rtol=0, atol=1e-12)
    points, deriv = route.points_at(row, p)
    assert np.allclose(points, route.position(s), rtol=0, atol=1e-12)


def test_turning_counts_the_s_curve_both_ways(turn):
    """Turning is absolute: the arcs' sweeps add up, though the S turns back by as much."""
    curve, route = turn
    a1, a2 = curve.arcs
    end = route.turning(np.array([0.0, curve.total_length]))
    assert end[1] - end[0] == pytest.approx(abs(a1.sweep_angle) + abs(a2.sweep_angle),
                                            abs=1e-12)
    signed = route.turns.signed(*route.native(np.array([0.0, curve.total_length])))
    assert signed[1] - signed[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize('s', [math.nan, 1e6])
def test_out_of_range_raises(s):
    route = coil_in_route(0.55)
    with pytest.raises(ValueError):
        route.position(s)


def test_only_the_ends_may_reach_infinity():
    with pytest.raises(ValueError, match='only the first piece may start'):
        Route.from_specs([SpiralSpec((0.0, 0.0), 1.0, 20.0, 10.0),
                          SpiralSpec((0.0, 0.0), 1.0, math.inf, 5.0)])
