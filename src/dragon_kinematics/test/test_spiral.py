"""Spiral closed forms against mpmath quadrature, differentiation and root finding."""

import math

from dragon_kinematics import spiral
from dragon_kinematics.scenarios import coil_in_route
import mpmath as mp
import numpy as np
import pytest

B = 0.55 / (2 * math.pi)


@pytest.fixture(scope='module', autouse=True)
def _digits():
    """Run this module's mpmath references at 30 digits; the caller's precision comes back."""
    with mp.workdps(30):
        yield


def mp_point(theta, b=B):
    theta = mp.mpf(theta)
    return mp.matrix([b * theta * mp.cos(theta), b * theta * mp.sin(theta)])


@pytest.mark.parametrize('theta', [0.0, 1e-6, 0.3, 2.0, 17.5, 32 * math.pi, 250.0])
def test_arc_length_matches_quadrature(theta):
    b = mp.mpf(0.55) / (2 * mp.pi)
    exact = mp.quad(lambda t: b * mp.sqrt(1 + t * t), [0, theta])
    got = spiral.arc_length(theta, float(b))
    assert abs(got - float(exact)) <= 4e-16 * max(1.0, float(exact))


def test_inverse_arc_length_is_machine_precise():
    theta = np.concatenate(([0.0], np.geomspace(1e-9, 400.0, 2000)))
    s = spiral.arc_length(theta, B)
    back = spiral.unchecked_theta_from_arc_length(s, B)
    # the round trip can only be as good as L(theta) itself: ~eps * L / L'
    scale = np.maximum(theta, 1.0)
    assert np.max(np.abs(back - theta) / scale) < 4e-15
    # and against mpmath's inverse at a few points
    for target in (1e-7, 0.01, 3.0, 442.6):
        ref = mp.findroot(lambda t: (mp.mpf(B) / 2) * (t * mp.sqrt(1 + t * t) + mp.asinh(t))
                          - target, 1.0 + math.sqrt(2 * target / B))
        got = spiral.unchecked_theta_from_arc_length(np.asarray(target), B)
        assert abs(float(got) - float(ref)) <= 4e-15 * max(1.0, float(ref))


@pytest.mark.parametrize('theta', [0.0, 0.5, 7.0, 60.0])
def test_tangent_and_curvature_closed_forms(theta):
    d1 = mp.matrix([mp.diff(lambda t: mp_point(t)[i], theta) for i in range(2)])
    d2 = mp.matrix([mp.diff(lambda t: mp_point(t)[i], theta, 2) for i in range(2)])
    speed = mp.sqrt(d1[0] ** 2 + d1[1] ** 2)
    tangent = spiral.tangent(theta)
    assert np.allclose(tangent, [float(d1[0] / speed), float(d1[1] / speed)], atol=1e-15)
    kappa = (d1[0] * d2[1] - d1[1] * d2[0]) / speed ** 3
    assert spiral.curvature(theta, B) == pytest.approx(float(kappa), rel=1e-14)
    # dX/dtheta on the coil-in route's spiral (what ``points_at`` hands the chain's Newton)
    deriv = coil_in_route(0.55).points_at(1, np.asarray(float(theta)))[1]
    assert np.allclose(deriv, [float(d1[0]), float(d1[1])], atol=1e-15)
    angle = spiral.tangent_angle(theta)
    assert math.cos(angle) == pytest.approx(tangent[0], abs=1e-14)
    assert math.sin(angle) == pytest.approx(tangent[1], abs=1e-14)


def test_point_and_pitch():
    p = spiral.point(32 * math.pi, spiral.spiral_b(0.55))
    assert np.allclose(p, [8.8, 0.0], atol=1e-13)
    # consecutive rings are one pitch apart along a ray
    r = np.linalg.norm(spiral.point(np.array([5.0, 5.0 + 2 * math.pi]), B), axis=-1)
    assert r[1] - r[0] == pytest.approx(0.55, abs=1e-14)


@pytest.mark.parametrize('call', [
    lambda: spiral.spiral_b(0.0), lambda: spiral.spiral_b(-1.0),
    lambda: spiral.spiral_b(math.nan), lambda: spiral.arc_length(-1.0, B),
    lambda: spiral.arc_length(math.nan, B), lambda: spiral.arc_length(1.0, 0.0),
])
def test_bad_input_raises(call):
    with pytest.raises(ValueError):
        call()
