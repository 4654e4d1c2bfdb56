"""
The turnaround's arcs: tangency to both spirals and between the arcs, the closed-form length.

In the polar frame (e_r, e_phi) at A = r e_r (theta = r / b) the coil-in direction is
T = -(e_r + theta e_phi) / sqrt(1 + theta^2) and the turn normal
N = (e_phi - theta e_r) / sqrt(1 + theta^2).
Then 2A + R N must have length R, giving R = r sqrt(1 + theta^2) / theta, and both arcs sweep
pi - 2 atan(1 / theta): the total length R (pi - 2 atan(1 / theta)) (worked by hand, not taken
from the module, which solves the tangency in Cartesian vectors).
"""

import math

from dragon_kinematics.turnaround_shape import Arc, turnaround_curve, TurnaroundShape
import mpmath as mp
import numpy as np
import pytest


def s_curve(pitch, radius=4.5, ratio=2.0):
    """Return the two-arc S-curve of the contest's kind."""
    return turnaround_curve(pitch, TurnaroundShape(radius, (ratio,)))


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
    assert np.allclose(c.arcs[0].point(0.0), a, atol=1e-12)
    assert np.allclose(c.arcs[1].point(c.arcs[1].length), -a, atol=1e-12)
    assert np.allclose(c.arcs[0].point(c.arcs[0].length), c.arcs[1].point(0.0), atol=1e-12)
    # G1: directions of motion match at A, at the arcs' junction and at B
    t_in = coil_in_direction(theta, b)
    # coil-out: -P(theta) with theta increasing
    t_out = np.array([float(mp.diff(lambda t: -b * t * mp.cos(t), theta)),
                      float(mp.diff(lambda t: -b * t * mp.sin(t), theta))])
    t_out = t_out / np.linalg.norm(t_out)
    assert np.allclose(arc_tangent(c.arcs[0], False), t_in, atol=1e-12)
    assert np.allclose(arc_tangent(c.arcs[0], True), arc_tangent(c.arcs[1], False), atol=1e-12)
    assert np.allclose(arc_tangent(c.arcs[1], True), t_out, atol=1e-12)
    assert np.allclose(t_in, t_out, atol=1e-12)       # the point reflection keeps directions
    # the arcs touch: centre distance = R1 + R2, first turning right, second left
    gap = np.linalg.norm(c.arcs[0].center - c.arcs[1].center)
    assert gap == pytest.approx(c.arcs[0].radius + c.arcs[1].radius, rel=1e-13)
    assert c.arcs[0].radius == pytest.approx(ratio * c.arcs[1].radius, rel=1e-14)
    assert c.arcs[0].sweep_angle < 0.0 < c.arcs[1].sweep_angle
    assert c.arcs[0].length == pytest.approx(c.arcs[0].radius * -c.arcs[0].sweep_angle, rel=1e-15)
    # closed form from the polar frame (module docstring)
    r_sum = radius * math.sqrt(1 + theta * theta) / theta
    assert c.arcs[0].radius + c.arcs[1].radius == pytest.approx(r_sum, rel=1e-13)
    sweep = math.pi - 2 * math.atan(1 / theta)
    assert c.total_length == pytest.approx(r_sum * sweep, rel=1e-13)
    assert c.arcs[1].sweep_angle == pytest.approx(sweep, rel=1e-13)


def test_contest_turnaround_values():
    c = s_curve(1.7)
    assert c.arcs[0].radius == pytest.approx(3.005, abs=5e-4)
    assert c.arcs[1].radius == pytest.approx(1.503, abs=5e-4)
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
    for arc in c.arcs:
        r = np.linalg.norm(arc.point(np.linspace(0.0, arc.length, 501)), axis=-1)
        assert r.max() <= 4.5 + 1e-12
        assert arc.farthest() == pytest.approx(r.max(), abs=1e-6)


def mp_fit(pitch, shape):
    """
    Solve the arcs of ``shape`` in mpmath from their definition (this file only).

    Unknowns: the radius scale lam and the sweep scale mu; arc i has radius lam k_i and sweep
    mu w_i, starts where the one before ends, heading as it ends; the last must end at -A. Two
    equations (the end point), solved by mp.findroot from the float fit's neighbourhood.
    """
    b = mp.mpf(pitch) / (2 * mp.pi)
    r = mp.mpf(shape.entry_radius)
    theta = r / b
    a = (r * mp.cos(theta), r * mp.sin(theta))
    t = (-(mp.cos(theta) - theta * mp.sin(theta)), -(mp.sin(theta) + theta * mp.cos(theta)))
    h0 = mp.atan2(t[1], t[0])

    def end(lam, mu):
        x, y, h = a[0], a[1], h0
        for k, w in zip(shape.radii, shape.sweeps):
            radius, sweep = lam * k, mu * w
            x += radius * 2 * mp.sin(abs(sweep) / 2) * mp.cos(h + sweep / 2)
            y += radius * 2 * mp.sin(abs(sweep) / 2) * mp.sin(h + sweep / 2)
            h += sweep
        return x + a[0], y + a[1]
    return end, h0


@pytest.mark.parametrize('radii, sweeps', [
    ((2.0, 3.0), ()), ((1.5, 2.5), ()), ((2.0, 2.0, 1.0), (-1.0, -1.0, 1.0, 1.0))])
def test_more_arcs_join_both_spirals_tangentially(radii, sweeps):
    shape = TurnaroundShape(4.5, radii, sweeps)
    curve = turnaround_curve(1.7, shape)
    assert len(curve.arcs) == shape.n_arcs
    b = 1.7 / (2 * math.pi)
    theta = 4.5 / b
    a = np.array([4.5 * math.cos(theta), 4.5 * math.sin(theta)])
    assert np.allclose(curve.arcs[0].point(0.0), a, atol=1e-12)
    assert np.allclose(curve.arcs[-1].point(curve.arcs[-1].length), -a, atol=1e-11)
    t_in = coil_in_direction(theta, b)
    assert np.allclose(arc_tangent(curve.arcs[0], False), t_in, atol=1e-12)
    assert np.allclose(arc_tangent(curve.arcs[-1], True), t_in, atol=1e-11)
    for first, second in zip(curve.arcs[:-1], curve.arcs[1:]):
        assert np.allclose(first.point(first.length), second.point(0.0), atol=1e-12)
        assert np.allclose(arc_tangent(first, True), arc_tangent(second, False), atol=1e-12)
    # radii and sweeps in the shape's proportions
    radius_scale = curve.arcs[-1].radius
    assert [arc.radius / radius_scale for arc in curve.arcs] == pytest.approx(
        list(shape.radii), rel=1e-13)
    sweep_scale = curve.arcs[-1].sweep_angle / shape.sweeps[-1]
    swept = [arc.sweep_angle / sweep_scale for arc in curve.arcs]
    assert swept == pytest.approx(list(shape.sweeps), rel=1e-13)
    # the same scales from an independent mpmath solve of the end point
    end, _ = mp_fit(1.7, shape)
    with mp.workdps(30):
        lam, mu = mp.findroot(lambda lam, mu: end(lam, mu), (radius_scale, sweep_scale))
    assert float(lam) == pytest.approx(radius_scale, rel=1e-12)
    assert float(mu) == pytest.approx(sweep_scale, rel=1e-12)
    assert curve.total_length == pytest.approx(
        float(lam * mu * sum(k * abs(w) for k, w in zip(shape.radii, shape.sweeps))),
        rel=1e-12)


def test_a_third_arc_changes_the_length():
    """Two arcs' length is ratio-free; sharing the first turn between two arcs is not."""
    lengths = [turnaround_curve(1.7, TurnaroundShape(4.5, radii)).total_length
               for radii in ((2.0, 2.0), (2.0, 3.0), (3.0, 2.0))]
    assert lengths[0] == pytest.approx(s_curve(1.7).total_length, abs=1e-12)
    assert lengths[1] < lengths[0] - 0.5 and lengths[2] > lengths[0] + 0.5


@pytest.mark.parametrize('ratios, sweeps, match', [
    ((), (), 'at least two arcs'), ((0.0,), (), 'radius_ratios'),
    ((2.0,), (-1.0, 1.0, 1.0), 'one weight per arc'),
    ((2.0,), (-1.0, 2.0), 'sum to 0'), ((2.0,), (0.0, 0.0), 'non-zero')])
def test_bad_shapes_are_refused_with_the_reason(ratios, sweeps, match):
    with pytest.raises(ValueError, match=match):
        TurnaroundShape(4.5, ratios, sweeps)


def test_arc_farthest_point_is_the_sampled_one():
    arc = Arc(center=np.array([1.0, 0.5]), radius=2.0, start_angle=-2.0, sweep_angle=3.5,
              length=7.0)
    r = np.linalg.norm(arc.point(np.linspace(0.0, 7.0, 200001)), axis=-1)
    assert arc.farthest() == pytest.approx(r.max(), abs=1e-9)
