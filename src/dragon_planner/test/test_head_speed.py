"""
Maximum head speed on the turnaround and on paths, checked against independent computations.

The reference chain is rebuilt here from scratch in mpmath (30 digits): the spiral arc length
in closed form, the two-arc S-curve from its tangency conditions, each handle as the nearest
root of the chord equation found by bracketing and ``mp.findroot``, and the speed ratio as
``mp.diff`` of a handle's arc length with respect to the head's.  None of it uses the
kinematics package.  A second check differentiates the kinematics positions numerically over
the whole window (no exact speeds involved).
"""

import math

from dragon_kinematics import contest, spiral
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError, place_chain
from dragon_kinematics.route import ArcSpec, LineSpec, Route, SpiralSpec
from dragon_kinematics.scenarios import turnaround
from dragon_kinematics.turnaround_shape import turnaround_curve
from dragon_planner import head_speed
from dragon_planner.head_speed import max_head_speed, max_head_speed_on_route
import mpmath as mp
import numpy as np
import pytest

PITCH, RADIUS, RATIO, LIMIT = 1.7, 4.5, 2.0, 2.0
LINKS = [2.86] + [1.65] * 222


class ReferencePath:
    """Coil-in spiral, arc1, arc2, coil-out spiral in mpmath; s = 0 at the arc entry."""

    def __init__(self, pitch, entry_radius, ratio):
        self.b = mp.mpf(pitch) / (2 * mp.pi)
        self.theta_e = mp.mpf(entry_radius) / self.b
        a = self._spiral(self.theta_e)
        d = self.b * mp.matrix([mp.cos(self.theta_e) - self.theta_e * mp.sin(self.theta_e),
                                mp.sin(self.theta_e) + self.theta_e * mp.cos(self.theta_e)])
        t = -d / mp.norm(d)                         # moving inward: theta decreasing
        n = mp.matrix([t[1], -t[0]])                # clockwise turn: centre on the right
        r_sum = -(a[0] ** 2 + a[1] ** 2) / (a[0] * n[0] + a[1] * n[1])
        self.r2 = r_sum / (1 + mp.mpf(ratio))
        self.r1 = r_sum - self.r2
        self.c1 = a + self.r1 * n
        self.c2 = -a - self.r2 * n
        touch = self.c1 + self.r1 * (self.c2 - self.c1) / r_sum
        self.alpha0 = mp.atan2(a[1] - self.c1[1], a[0] - self.c1[0])
        alpha1 = mp.atan2(touch[1] - self.c1[1], touch[0] - self.c1[0])
        self.len1 = self.r1 * ((self.alpha0 - alpha1) % (2 * mp.pi))
        self.beta0 = mp.atan2(touch[1] - self.c2[1], touch[0] - self.c2[0])
        beta1 = mp.atan2(-a[1] - self.c2[1], -a[0] - self.c2[0])
        self.len2 = self.r2 * ((beta1 - self.beta0) % (2 * mp.pi))
        self.length = self.len1 + self.len2
        self.arc_e = self._arc_length(self.theta_e)

    def _spiral(self, theta):
        return self.b * theta * mp.matrix([mp.cos(theta), mp.sin(theta)])

    def _arc_length(self, theta):
        return self.b / 2 * (theta * mp.sqrt(1 + theta ** 2) + mp.asinh(theta))

    def _theta_at(self, arc):
        guess = mp.sqrt(2 * arc / self.b)
        return mp.findroot(lambda th: self._arc_length(th) - arc, guess)

    def point(self, s):
        s = mp.mpf(s)
        if s <= 0:
            return self._spiral(self._theta_at(self.arc_e - s))
        if s <= self.len1:
            ang = self.alpha0 - s / self.r1
            return self.c1 + self.r1 * mp.matrix([mp.cos(ang), mp.sin(ang)])
        if s <= self.length:
            ang = self.beta0 + (s - self.len1) / self.r2
            return self.c2 + self.r2 * mp.matrix([mp.cos(ang), mp.sin(ang)])
        return -self._spiral(self._theta_at(self.arc_e + s - self.length))

    def chain(self, s_head, n_handles):
        """Arc lengths of handles 0 .. n_handles - 1: nearest chord root behind each."""
        s = [mp.mpf(s_head)]
        for k in range(n_handles - 1):
            p_k, d = self.point(s[-1]), mp.mpf(LINKS[k])

            def gap(sigma):
                return mp.norm(self.point(s[-1] - sigma) - p_k) - d

            lo = d                                  # a chord never exceeds its arc
            hi = lo
            while gap(hi) < 0:
                lo, hi = hi, hi + d / 50
            s.append(s[-1] - mp.findroot(gap, (lo, hi), solver='anderson'))
        return s

    def ratio(self, s_head, k):
        """Speed of handle k / head speed = d s_k / d s_head."""
        return mp.diff(lambda x: self.chain(x, k + 1)[k], s_head)


@pytest.fixture(scope='module')
def result():
    return max_head_speed()


@pytest.fixture(scope='module')
def reference():
    with mp.workdps(30):
        yield ReferencePath(PITCH, RADIUS, RATIO)


def test_default_answer_against_mpmath(result, reference):
    """At the reported moment the mpmath ratio gives the same speed; nearby is no higher."""
    assert result.handle_index in result.tied_handles
    assert -100.0 <= result.time <= 100.0
    assert result.head_s == pytest.approx(result.head_speed * result.time, abs=1e-9)
    with mp.workdps(30):
        k = result.handle_index
        rho = reference.ratio(result.head_s, k)
        assert float(rho) == pytest.approx(result.max_speed_ratio, abs=1e-9)
        assert float(LIMIT / rho) == pytest.approx(result.head_speed, abs=1e-9)
        # Independent maximisation of the reference ratio (golden section in mpmath).
        a, b = mp.mpf(result.head_s) - mp.mpf('0.05'), mp.mpf(result.head_s) + mp.mpf('0.05')
        g = (mp.sqrt(5) - 1) / 2
        c, d = b - g * (b - a), a + g * (b - a)
        fc, fd = reference.ratio(c, k), reference.ratio(d, k)
        while b - a > mp.mpf('1e-6'):
            if fc > fd:
                b, d, fd = d, c, fc
                c = b - g * (b - a)
                fc = reference.ratio(c, k)
            else:
                a, c, fc = c, d, fd
                d = a + g * (b - a)
                fd = reference.ratio(d, k)
        rho_max = max(fc, fd)
        assert float(LIMIT / rho_max) == pytest.approx(result.head_speed, abs=1e-9)
        assert float((a + b) / 2) == pytest.approx(result.head_s, abs=1e-5)
        # Handles on the same arc move together: the next ones tie, the one past them not.
        last = max(result.tied_handles)
        for j in result.tied_handles[1:]:
            assert float(reference.ratio(result.head_s, j)) == pytest.approx(float(rho), abs=1e-9)
        assert reference.ratio(result.head_s, last + 1) < rho - mp.mpf('1e-6')


def _fd_ratio(scenario, taus, h=1e-5):
    """Speed ratios from central differences of kinematics positions (no exact speeds)."""
    plus = scenario.state(taus + h).positions
    minus = scenario.state(taus - h).positions
    return np.linalg.norm(plus - minus, axis=-1) / (2.0 * h)


def test_no_faster_handle_anywhere_in_the_window(result):
    """Brute force over the whole window in time at the answer: nobody exceeds the limit."""
    v = result.head_speed
    scenario = turnaround(PITCH, head_speed=1.0, turnaround_radius=RADIUS, radius_ratio=RATIO)
    coarse = np.arange(-100.0 * v, 100.0 * v, 0.05)
    peak = np.max(_fd_ratio(scenario, coarse))
    assert v * peak <= LIMIT + 1e-8
    fine = result.head_s + np.linspace(-0.05, 0.05, 201)
    rho = _fd_ratio(scenario, fine)
    assert v * np.max(rho) <= LIMIT + 1e-8
    assert v * np.max(rho) == pytest.approx(LIMIT, abs=1e-6)
    assert v * 1.000001 * np.max(rho) > LIMIT


@pytest.mark.parametrize('t_end', [5.0, 11.0])
def test_window_edge_fixed_point(t_end):
    """
    A window that ends before the global maximum: M depends on v, the fixed point matters.

    The maximum then sits at the window's end, so the answer must satisfy v * rho(v t_end)
    = limit with the head exactly at the end of the window; brute force confirms nothing in
    the window exceeds the limit and a slightly faster head would.
    """
    r = max_head_speed(t_end=t_end)
    v = r.head_speed
    assert r.time == pytest.approx(t_end, abs=1e-9)
    scenario = turnaround(PITCH, head_speed=1.0, turnaround_radius=RADIUS, radius_ratio=RATIO)
    taus = np.append(np.arange(-100.0 * v, t_end * v, 0.05), t_end * v)
    rho = _fd_ratio(scenario, taus)
    assert v * np.max(rho) <= LIMIT + 1e-8
    assert v * np.max(rho[:, -1]) == pytest.approx(LIMIT, abs=1e-7)
    faster = v * 1.00001
    beyond = _fd_ratio(scenario, np.array([t_end * faster]))
    assert faster * np.max(beyond) > LIMIT


def test_speed_limit_scales_the_answer(result):
    """Ratios are geometric: halving the limit halves the speed if the argmax stays inside."""
    half = max_head_speed(speed_limit=1.0, t_start=-200.0, t_end=200.0)
    assert half.head_speed == pytest.approx(result.head_speed / 2.0, abs=1e-9)
    assert half.handle_index == result.handle_index


@pytest.mark.parametrize('kwargs, match', [
    ({'speed_limit': 0.0}, 'speed_limit'),
    ({'speed_limit': float('nan')}, 'finite'),
    ({'t_start': 10.0, 't_end': 10.0}, 'window'),
    ({'t_start': 10.0, 't_end': -10.0}, 'window'),
    ({'t_end': float('inf')}, 'finite'),
    ({'grid_step': -1.0}, 'grid_step'),
    ({'pitch': -1.7}, 'pitch'),
    ({'turnaround_radius': 0.0}, 'radius'),
    ({'speed_limit': '2'}, 'number'),
])
def test_bad_input_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        max_head_speed(**kwargs)


@pytest.mark.parametrize('guess', [1.0, 50.0])
def test_the_first_guess_does_not_change_the_answer(result, guess, monkeypatch):
    """
    A guess whose window misses the peak (v0 = limit / 50) or is the widest (v0 = limit).

    The fixed point then settles by the bracketing path, or from the widest window, and must
    reach the same speed, moment and handles as the default guess (mpmath-checked above).
    """
    monkeypatch.setattr(head_speed, 'GUESS_RATIO', guess)
    other = max_head_speed()
    assert other.head_speed == pytest.approx(result.head_speed, abs=1e-12)
    assert other.time == pytest.approx(result.time, abs=1e-9)
    assert other.tied_handles == result.tied_handles


# --- a path of your own ----------------------------------------------------------------------
# Reference: every handle is placed on a dense grid of head positions (2 mm, by
# ``place_chain``, itself checked against a brute force in dragon_kinematics/test); its speed
# ratio is the central difference |P_k(s + h) - P_k(s - h)| / 2h (h = 1e-7 m). The module's
# answer must be at least every sampled ratio (it is the supremum) and within the grid's
# resolution of the best of them.


def finite_difference_max(route, links, spacing=2e-3, h=1e-7):
    """Return (largest sampled ratio, its handle, its head s) over the whole route."""
    heads = np.linspace(h, route.length - h, int(route.length / spacing) + 1)
    ahead = place_chain(route, heads + h, links).positions
    behind = place_chain(route, heads - h, links).positions
    ratio = np.hypot(*np.moveaxis(ahead - behind, -1, 0)) / (2.0 * h)
    k, j = np.unravel_index(np.argmax(ratio), ratio.shape)
    return float(ratio[k, j]), int(k), float(heads[j])


BEND = Route.from_pieces([ArcSpec((0.0, 3.0), 3.0, -math.pi / 2.0, math.pi / 2.0),
                          LineSpec((3.0, 3.0), (3.0, 23.0))])


def _corners(seed=3):
    rng = np.random.default_rng(seed)
    heading = np.cumsum(rng.uniform(-0.7, 0.7, 12))
    steps = rng.uniform(2.0, 5.0, 12)[:, None] * np.stack([np.cos(heading), np.sin(heading)],
                                                          axis=-1)
    return Route.from_points(np.concatenate([[[0.0, 0.0]], np.cumsum(steps, axis=0)]))


@pytest.mark.parametrize('route, rtol', [(BEND, 1e-6), (_corners(), 5e-3)],
                         ids=['arc then line (smooth maximum)', 'polyline (a jump at a corner)'])
def test_the_maximum_is_the_finite_differences(route, rtol):
    geometry = BenchGeometry(n_benches=6)
    result = max_head_speed_on_route(route, 2.0, geometry)
    value, handle, head_s = finite_difference_max(route, geometry.link_lengths())
    assert result.max_speed_ratio >= value * (1.0 - 1e-6)
    assert result.max_speed_ratio <= value * (1.0 + rtol)
    assert result.head_speed == pytest.approx(2.0 / result.max_speed_ratio, rel=1e-15)
    if rtol < 1e-5:         # a smooth maximum: the same place and handle
        assert result.head_s == pytest.approx(head_s, abs=5e-3)
        assert handle in result.tied_handles
    # the answer is met there: one-sided differences on the side of the supremum
    links = geometry.link_lengths()
    at = np.array([result.head_s - 2e-7, result.head_s, result.head_s + 2e-7])
    p = place_chain(route, np.clip(at, 0.0, route.length), links).positions
    sides = np.hypot(*np.moveaxis(np.diff(p, axis=1), -1, 0)) / 2e-7
    assert sides.max() == pytest.approx(result.max_speed_ratio, rel=1e-5)


def test_along_a_line_the_head_may_go_at_the_limit():
    result = max_head_speed_on_route(Route.from_points([(0, 0), (30, 10)]), 1.5,
                                     BenchGeometry(n_benches=8))
    assert result.head_speed == pytest.approx(1.5, rel=1e-14)
    assert result.tied_handles == tuple(range(9))


def test_the_contest_turnaround_as_a_route_gives_problem_5():
    """
    Spiral, the S-curve's arcs, the coil-out, over the contest's window at its answer.

    At 1.246266 m/s the window t in [-100, 100] s is s in [-124.63, 124.63] m about the arc
    entry; the maximum lies inside, so the route's answer is the contest's.
    """
    reach = 100.0 * 1.246266
    curve = turnaround_curve(1.7)
    b = 1.7 / (2.0 * math.pi)

    def theta_at(length):
        return float(spiral.unchecked_theta_from_arc_length(np.array([length]), b)[0])
    at_entry = float(spiral.arc_length(curve.entry_theta, b))
    arcs = [ArcSpec(tuple(a.center), a.radius, a.start_angle, a.sweep_angle)
            for a in curve.arcs]
    route = Route.from_pieces(
        [SpiralSpec((0.0, 0.0), 1.7, theta_at(at_entry + reach), curve.entry_theta), *arcs,
         SpiralSpec((0.0, 0.0), -1.7, curve.exit_theta,
                    theta_at(at_entry + reach - curve.total_length))])
    assert route.length == pytest.approx(2.0 * reach, abs=1e-9)
    result = max_head_speed_on_route(route, contest.SPEED_LIMIT_M_S, BenchGeometry())
    assert round(result.head_speed, 6) == 1.246266
    assert result.handle_index == 3


def test_a_route_the_chain_cannot_follow_has_no_head_speed():
    a = math.radians(150.0)
    hairpin = Route.from_points([(0, 0), (10, 0), (10 + 8 * math.cos(a), 8 * math.sin(a))])
    with pytest.raises(ChainError, match='at t = 12.86 s handle 1: its point at the spacing'):
        max_head_speed_on_route(hairpin, 2.0, BenchGeometry(n_benches=5))
