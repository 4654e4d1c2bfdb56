"""
S-curve: tangency to both spirals and between the arcs, and the closed-form length.

In the polar frame (e_r, e_phi) at A = r e_r (theta = r / b) the coil-in direction is
T = -(e_r + theta e_phi) / sqrt(1 + theta^2) and the turn normal
N = (e_phi - theta e_r) / sqrt(1 + theta^2).
Then 2A + R N must have length R, giving R = r sqrt(1 + theta^2) / theta, and both arcs sweep
pi - 2 atan(1 / theta): the total length R (pi - 2 atan(1 / theta)) (worked by hand, not taken
from the module, which solves the tangency in Cartesian vectors).
"""

import math

from dragon_kinematics.s_curve import s_curve
import mpmath as mp
import numpy as np
import pytest


def arc_tangent(arc, at_end):
    a = arc.start_angle + (arc.sweep_angle if at_end else 0.0)
    sign = math.copysign(1.0, arc.sweep_angle)
    return sign * np.array([-math.sin(a), math.cos(a)])


def coil_in_direction(theta, b):
    """Motion direction on the coil-in spiral (theta decreasing): -dP/dtheta by mp.diff."""
    d = -np.array([float(mp.diff(lambda t: b * t * mp.cos(t), theta)),
                   float(mp.diff(lambda t: b * t * mp.sin(t), theta))])
    return d / np.linalg.norm(d)


@pytest.mark.parametrize('pitch,radius,ratio', [(1.7, 4.5, 2.0), (0.55, 4.5, 1.0),
                                                (1.2, 3.0, 3.5), (2.5, 6.0, 0.4)])
def test_tangencies(pitch, radius, ratio):
    c = s_curve(pitch, radius, ratio)
    b = pitch / (2 * math.pi)
    theta = radius / b
    a = np.array([radius * math.cos(theta), radius * math.sin(theta)])
    assert c.entry_theta == pytest.approx(theta, rel=1e-15)
    assert c.exit_theta == pytest.approx(theta, rel=1e-15)
    assert np.allclose(c.entry_point, a, atol=1e-13)
    assert np.allclose(c.exit_point, -a, atol=1e-13)
    assert np.allclose(c.arc1.point(0.0), a, atol=1e-12)
    assert np.allclose(c.arc2.point(c.arc2.length), -a, atol=1e-12)
    assert np.allclose(c.arc1.point(c.arc1.length), c.arc2.point(0.0), atol=1e-12)
    # G1: directions of motion match at A, at the arcs' junction and at B
    t_in = coil_in_direction(theta, b)
    # coil-out: -P(theta) with theta increasing
    t_out = np.array([float(mp.diff(lambda t: -b * t * mp.cos(t), theta)),
                      float(mp.diff(lambda t: -b * t * mp.sin(t), theta))])
    t_out = t_out / np.linalg.norm(t_out)
    assert np.allclose(arc_tangent(c.arc1, False), t_in, atol=1e-12)
    assert np.allclose(arc_tangent(c.arc1, True), arc_tangent(c.arc2, False), atol=1e-12)
    assert np.allclose(arc_tangent(c.arc2, True), t_out, atol=1e-12)
    assert np.allclose(t_in, t_out, atol=1e-12)       # the point reflection keeps directions
    # the arcs touch: centre distance = R1 + R2, first turning right, second left
    gap = np.linalg.norm(c.arc1.center - c.arc2.center)
    assert gap == pytest.approx(c.arc1.radius + c.arc2.radius, rel=1e-13)
    assert c.arc1.radius == pytest.approx(ratio * c.arc2.radius, rel=1e-14)
    assert c.arc1.sweep_angle < 0.0 < c.arc2.sweep_angle
    assert c.arc1.length == pytest.approx(c.arc1.radius * -c.arc1.sweep_angle, rel=1e-15)
    # closed form from the polar frame (module docstring)
    r_sum = radius * math.sqrt(1 + theta * theta) / theta
    assert c.arc1.radius + c.arc2.radius == pytest.approx(r_sum, rel=1e-13)
    sweep = math.pi - 2 * math.atan(1 / theta)
    assert c.total_length == pytest.approx(r_sum * sweep, rel=1e-13)
    assert c.arc2.sweep_angle == pytest.approx(sweep, rel=1e-13)


def test_contest_turnaround_values():
    c = s_curve(1.7)
    assert c.arc1.radius == pytest.approx(3.005, abs=5e-4)
    assert c.arc2.radius == pytest.approx(1.503, abs=5e-4)
    assert c.total_length == pytest.approx(13.62, abs=5e-3)


def test_total_length_does_not_depend_on_ratio():
    lengths = [s_curve(1.7, 4.5, q).total_length for q in (0.25, 1.0, 2.0, 3.0, 10.0)]
    assert np.ptp(lengths) < 1e-12


@pytest.mark.parametrize('args', [(0.0,), (-1.7,), (math.nan,), (1.7, 0.0), (1.7, -4.5),
                                  (1.7, math.inf), (1.7, 4.5, 0.0), (1.7, 4.5, -2.0),
                                  (1.7, 4.5, math.nan), ('1.7',)])
def test_bad_input_raises(args):
    with pytest.raises(ValueError):
        s_curve(*args)


@pytest.mark.parametrize('pitch', [0.3, 1.7, 4.0, 9.0])
@pytest.mark.parametrize('ratio', [0.1, 1.0, 2.0, 20.0])
def test_arcs_stay_inside_the_turnaround_circle(pitch, ratio):
    c = s_curve(pitch, 4.5, ratio)
    for arc in (c.arc1, c.arc2):
        r = np.linalg.norm(arc.point(np.linspace(0.0, arc.length, 501)), axis=-1)
        assert r.max() <= 4.5 + 1e-12
