"""Piecewise paths: positions against the spiral / arc formulas, derivatives, joints, kinds."""

import math

from dragon_kinematics import paths, spiral
from dragon_kinematics.paths import (ArcPiece, coil_in_path, CoilInSpiral, PiecewisePath,
                                     SEGMENT_ARC1, SEGMENT_ARC2, SEGMENT_COIL_IN,
                                     SEGMENT_COIL_OUT, turnaround_path)
from dragon_kinematics.s_curve import s_curve
import mpmath as mp
import numpy as np
import pytest


@pytest.fixture(scope='module', autouse=True)
def _digits():
    """Run this module's mpmath references at 30 digits; the caller's precision comes back."""
    with mp.workdps(30):
        yield


def test_segment_constants_match_dragon_state_msg():
    assert (paths.SEGMENT_COIL_IN, paths.SEGMENT_ARC1, paths.SEGMENT_ARC2,
            paths.SEGMENT_COIL_OUT) == (0, 1, 2, 3)


def test_coil_in_path_positions_against_mpmath():
    path = coil_in_path(0.55, 32 * math.pi)
    b = mp.mpf(0.55) / (2 * mp.pi)

    def length(t):
        return b / 2 * (t * mp.sqrt(1 + t * t) + mp.asinh(t))

    s = np.array([-300.0, -1.0, 0.0, 0.5, 100.0, 400.0, 442.0])
    got = path.position(s)
    for si, gi in zip(s, got):
        theta = mp.findroot(lambda t: length(32 * mp.pi) - length(t) - si, 60)
        ref = (b * theta * mp.cos(theta), b * theta * mp.sin(theta))
        assert abs(gi[0] - float(ref[0])) < 1e-12 and abs(gi[1] - float(ref[1])) < 1e-12
    assert np.allclose(path.position(0.0), [8.8, 0.0], atol=1e-13)
    assert path.s_min == -math.inf
    assert path.s_max == pytest.approx(float(length(32 * mp.pi)), rel=1e-15)
    assert np.allclose(path.position(path.s_max), [0.0, 0.0], atol=1e-12)


@pytest.fixture(scope='module')
def turn():
    curve = s_curve(1.7)
    return curve, turnaround_path(1.7, curve)


def test_turnaround_layout(turn):
    curve, path = turn
    assert np.allclose(path.joints, [0.0, curve.arc1.length, curve.total_length], atol=1e-15)
    assert path.s_min == -math.inf and path.s_max == math.inf
    kinds = path.kinds[path.locate(np.array([-5.0, 0.0, 1.0, curve.arc1.length + 0.1, 13.7,
                                             50.0]))[0]]
    assert kinds.dtype == np.uint8
    assert list(kinds) == [SEGMENT_COIL_IN, SEGMENT_ARC1, SEGMENT_ARC1, SEGMENT_ARC2,
                           SEGMENT_COIL_OUT, SEGMENT_COIL_OUT]
    assert np.allclose(path.position(0.0), curve.entry_point, atol=1e-12)
    assert np.allclose(path.position(curve.total_length), curve.exit_point, atol=1e-12)
    # arc points lie on their circles
    on1 = path.position(np.linspace(0, curve.arc1.length, 7))
    assert np.allclose(np.linalg.norm(on1 - curve.arc1.center, axis=-1), curve.arc1.radius)
    on2 = path.position(np.linspace(curve.arc1.length, curve.total_length, 7))
    assert np.allclose(np.linalg.norm(on2 - curve.arc2.center, axis=-1), curve.arc2.radius)
    # coil-out points are reflections of the coil-in spiral, s measured from B outward
    b = 1.7 / (2 * math.pi)
    theta = spiral.unchecked_theta_from_arc_length(
        np.asarray(spiral.arc_length(curve.exit_theta, b) + 20.0), b)
    assert np.allclose(path.position(curve.total_length + 20.0), -spiral.point(theta, b),
                       atol=1e-12)


def test_tangent_and_curvature_are_derivatives(turn):
    curve, path = turn
    h = 1e-4
    samples = [(-40.0, -1), (-0.5, -1), (3.0, -1), (curve.arc1.length + 2.0, 1),
               (curve.total_length + 0.7, 1), (curve.total_length + 80.0, 1)]
    for s, sign in samples:
        p = path.position(np.array([s - 2 * h, s - h, s, s + h, s + 2 * h]))
        d1 = (p[0] - 8 * p[1] + 8 * p[3] - p[4]) / (12 * h)      # 4th-order differences
        d2 = (-p[0] + 16 * p[1] - 30 * p[2] + 16 * p[3] - p[4]) / (12 * h * h)
        t = path.tangent(s)
        assert np.allclose(t, d1, atol=1e-10)
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-15)
        kappa = path.curvature(s)
        assert kappa == pytest.approx(d1[0] * d2[1] - d1[1] * d2[0], abs=2e-6)
        assert math.copysign(1.0, kappa) == sign
    assert path.curvature(1.0) == pytest.approx(-1.0 / curve.arc1.radius, rel=1e-15)
    assert path.curvature(12.0) == pytest.approx(1.0 / curve.arc2.radius, rel=1e-15)


def test_joints_are_g1(turn):
    _, path = turn
    eps = 1e-9
    for s in path.joints:
        left, right = path.position(s - eps), path.position(s + eps)
        assert np.linalg.norm(left - right) < 3 * eps
        assert np.allclose(path.tangent(s - eps), path.tangent(s + eps), atol=1e-8)


def test_locate_round_trip(turn):
    _, path = turn
    s = np.array([[-200.0, -1e-3, 0.0], [4.0, 11.0, 13.0], [13.7, 30.0, 400.0]])
    idx, p = path.locate(s)
    assert np.allclose(path.s_of(idx, p), s, rtol=0, atol=1e-12)


def test_non_g1_joint_is_rejected():
    spiral_in = CoilInSpiral(pitch=1.0, theta_start=math.inf, theta_end=10.0)
    wrong = ArcPiece(center=np.zeros(2), radius=1.0, start_angle=0.0, sweep_angle=1.0,
                     kind=SEGMENT_ARC1)
    with pytest.raises(ValueError, match='G1'):
        PiecewisePath([spiral_in, wrong])


@pytest.mark.parametrize('s', [math.nan, 1e6])
def test_out_of_range_raises(s):
    path = coil_in_path(0.55, 32 * math.pi)
    with pytest.raises(ValueError):
        path.position(s)


@pytest.mark.parametrize('make', [
    lambda: coil_in_path(0.0), lambda: coil_in_path(0.55, -1.0),
    lambda: ArcPiece(np.zeros(2), -1.0, 0.0, 1.0),
    lambda: ArcPiece(np.zeros(2), 1.0, 0.0, 0.0),
    lambda: ArcPiece(np.array([math.nan, 0.0]), 1.0, 0.0, 1.0),
    lambda: CoilInSpiral(pitch=1.0, theta_start=1.0, theta_end=2.0),
    lambda: PiecewisePath([]),
])
def test_bad_segments_raise(make):
    with pytest.raises(ValueError):
        make()


def test_arc_only_path_kind():
    arc = ArcPiece(np.array([1.0, 2.0]), 2.0, 0.5, -2.0, kind=SEGMENT_ARC2)
    path = PiecewisePath([arc], s_origin=10.0)
    assert path.s_min == 10.0 and path.s_max == pytest.approx(14.0)
    assert path.kinds[path.locate(12.0)[0]] == SEGMENT_ARC2
    assert np.allclose(path.position(10.0), [1 + 2 * math.cos(0.5), 2 + 2 * math.sin(0.5)])
