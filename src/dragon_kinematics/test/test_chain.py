"""
The chain against an independent mpmath reference, handle by handle.

Reference (this file only): the path is rebuilt in mpmath from its definition (the S-curve by
a numerical root of the tangency condition |C1 - C2| = R1 + R2, not the module's closed form),
each piece parameterised by tau increasing along the motion (-theta on the coil-in spiral, the
polar angle about the centre on the arcs, theta on the coil-out spiral). Handle k+1 is found by
a dense float scan backwards from handle k for the FIRST sign change of |X(tau) - X_k| - d
(brute force: this is what "nearest root" means) and refined by mp.findroot at 30 digits.
Speeds: central differences of the reference positions in time (h = 1e-6 s, error ~h^2 = 1e-12),
except at t = 0 of the turnaround where the head sits on the joint spiral/arc1: the
acceleration jumps there, so central differences would be first order (error ~h), and we use
second-order one-sided differences from each side instead (both must agree with the module).
"""

import math

from dragon_kinematics import chain
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError, place_chain
from dragon_kinematics.route import Route, SpiralSpec
from dragon_kinematics.scenarios import coil_in, turnaround
from dragon_kinematics.walk import walk_back
from hypothesis import given, settings, strategies as st
import mpmath as mp
import numpy as np
import pytest

H_DIFF = '1e-6'  # finite-difference step (s), read at the module's precision
TOL_POS = 1e-9
TOL_SPEED = 1e-9


@pytest.fixture(scope='module', autouse=True)
def _digits():
    """Run this module's mpmath references at 30 digits; the caller's precision comes back."""
    with mp.workdps(30):
        yield


class _Piece:
    """A path piece in tau (increasing along the motion); s(tau) is its arc length map."""

    def __init__(self, point, fpoint, lo, hi, scan_step, s_of_tau, tau_of_s):
        self.point, self.fpoint = point, fpoint
        self.lo, self.hi, self.scan_step = lo, hi, scan_step
        self.s_of_tau, self.tau_of_s = s_of_tau, tau_of_s


def _spiral_length(b, theta):
    return b / 2 * (theta * mp.sqrt(1 + theta * theta) + mp.asinh(theta))


def _theta_of_length(b, length):
    return mp.findroot(lambda t: _spiral_length(b, t) - length,
                       mp.sqrt(2 * length / b) + mp.mpf('1e-3'))


class RefPath:
    """mpmath model of a coil-in spiral (optionally followed by the S-curve and coil-out)."""

    def __init__(self, pitch, theta0=None, radius=None, ratio=None):
        b = mp.mpf(pitch) / (2 * mp.pi)
        self.b = b
        fb = float(b)
        if radius is None:                      # coil-in alone, s = 0 at theta0
            l0 = _spiral_length(b, mp.mpf(theta0))
            self.pieces = [_Piece(
                lambda tau: (-b * tau * mp.cos(-tau), -b * tau * mp.sin(-tau)),
                lambda tau: np.stack((-fb * tau * np.cos(-tau), -fb * tau * np.sin(-tau)), -1),
                -mp.inf, mp.mpf(0), 0.002,
                lambda tau: l0 - _spiral_length(b, -tau),
                lambda s: -_theta_of_length(b, l0 - s))]
            return
        theta_a = mp.mpf(radius) / b
        a = mp.matrix([b * theta_a * mp.cos(theta_a), b * theta_a * mp.sin(theta_a)])
        d = -mp.matrix([mp.diff(lambda t: b * t * mp.cos(t), theta_a),
                        mp.diff(lambda t: b * t * mp.sin(t), theta_a)])
        t = d / mp.norm(d)
        n = mp.matrix([t[1], -t[0]])
        q = mp.mpf(ratio)

        def gap(r2):
            c1 = a + q * r2 * n
            c2 = -a - r2 * n
            return mp.norm(c1 - c2) - (q + 1) * r2

        r2 = mp.findroot(gap, mp.mpf(radius) / (q + 1))
        r1 = q * r2
        c1 = a + r1 * n
        c2 = -a - r2 * n
        p = c1 + r1 * (c2 - c1) / mp.norm(c2 - c1)
        phi_a = mp.atan2(a[1] - c1[1], a[0] - c1[0])
        phi_p = mp.atan2(p[1] - c1[1], p[0] - c1[0])
        sweep1 = (phi_a - phi_p) % (2 * mp.pi)
        psi_p = mp.atan2(p[1] - c2[1], p[0] - c2[0])
        psi_b = mp.atan2(-a[1] - c2[1], -a[0] - c2[0])
        sweep2 = (psi_b - psi_p) % (2 * mp.pi)
        l1, l2 = r1 * sweep1, r2 * sweep2
        la = _spiral_length(b, theta_a)
        self.arc_lengths = (l1, l2)
        self.r = (r1, r2)
        fc1, fc2, fr1, fr2 = [float(c1[0]), float(c1[1])], [float(c2[0]), float(c2[1])], \
            float(r1), float(r2)
        self.pieces = [
            _Piece(lambda tau: (-b * tau * mp.cos(-tau), -b * tau * mp.sin(-tau)),
                   lambda tau: np.stack((-fb * tau * np.cos(-tau),
                                         -fb * tau * np.sin(-tau)), -1),
                   -mp.inf, -theta_a, 0.002,
                   lambda tau: la - _spiral_length(b, -tau),
                   lambda s: -_theta_of_length(b, la - s)),
            _Piece(lambda tau: (c1[0] + r1 * mp.cos(-tau), c1[1] + r1 * mp.sin(-tau)),
                   lambda tau: np.stack((fc1[0] + fr1 * np.cos(-tau),
                                         fc1[1] + fr1 * np.sin(-tau)), -1),
                   -phi_a, -phi_a + sweep1, 0.002,
                   lambda tau: r1 * (tau + phi_a),
                   lambda s: -phi_a + s / r1),
            _Piece(lambda tau: (c2[0] + r2 * mp.cos(tau), c2[1] + r2 * mp.sin(tau)),
                   lambda tau: np.stack((fc2[0] + fr2 * np.cos(tau),
                                         fc2[1] + fr2 * np.sin(tau)), -1),
                   psi_p, psi_p + sweep2, 0.002,
                   lambda tau: l1 + r2 * (tau - psi_p),
                   lambda s: psi_p + (s - l1) / r2),
            _Piece(lambda tau: (-b * tau * mp.cos(tau), -b * tau * mp.sin(tau)),
                   lambda tau: np.stack((-fb * tau * np.cos(tau), -fb * tau * np.sin(tau)), -1),
                   theta_a, mp.inf, 0.002,
                   lambda tau: l1 + l2 + _spiral_length(b, tau) - la,
                   lambda s: _theta_of_length(b, la + s - l1 - l2)),
        ]

    def head(self, s):
        """Return (piece index, tau) of the point at arc length s."""
        s = mp.mpf(s)
        for i, piece in enumerate(self.pieces):
            if i == len(self.pieces) - 1 or s < piece.s_of_tau(piece.hi):
                return i, piece.tau_of_s(s)
        raise AssertionError('unreachable')

    def behind(self, i, tau, d):
        """Find the nearest point behind piece i at tau, at chord d: dense scan, first crossing."""
        qx, qy = self.pieces[i].point(tau)
        fq = np.array([float(qx), float(qy)])
        d = mp.mpf(d)
        for j in range(i, -1, -1):
            piece = self.pieces[j]
            top = float(tau) if j == i else float(piece.hi)
            lo = float(piece.lo)
            while top > lo:
                grid = top - piece.scan_step * np.arange(0, 2001)
                if grid[-1] < lo:
                    grid = np.append(grid[grid > lo], lo)
                f = np.linalg.norm(piece.fpoint(grid) - fq, axis=-1) - float(d)
                hit = np.flatnonzero(f >= 0.0)
                assert hit.size == 0 or hit[0] > 0     # the previous piece had no crossing
                if hit.size:
                    k = hit[0]
                    bracket = (mp.mpf(grid[k]), mp.mpf(grid[k - 1]))

                    def g(t):
                        x, y = piece.point(t)
                        return (x - qx) ** 2 + (y - qy) ** 2 - d * d

                    root = mp.findroot(g, bracket, solver='anderson')
                    assert bracket[0] - 1e-12 <= root <= bracket[1] + 1e-12
                    return j, root
                top = float(grid[-1])
        raise AssertionError('no root behind')

    def chain(self, s_head, links):
        """Return the positions (H, 2) as mpf of all handles, head at arc length s_head."""
        i, tau = self.head(s_head)
        out = [self.pieces[i].point(tau)]
        for d in links:
            i, tau = self.behind(i, tau, d)
            out.append(self.pieces[i].point(tau))
        return out


def _as_float(chain):
    return np.array([[float(x), float(y)] for x, y in chain])


def _velocity(ref, s_head, speed, links, one_sided=0):
    """Return reference velocities (H, 2) m/s: central (one_sided=0) or one-sided (+1 / -1)."""
    h = mp.mpf(H_DIFF)
    s = mp.mpf(s_head)
    v = mp.mpf(speed)
    if one_sided == 0:
        plus, minus = ref.chain(s + v * h, links), ref.chain(s - v * h, links)
        return np.array([[float((p[0] - m[0]) / (2 * h)), float((p[1] - m[1]) / (2 * h))]
                         for p, m in zip(plus, minus)])
    e = one_sided
    c0 = ref.chain(s, links)
    c1 = ref.chain(s + e * v * h, links)
    c2 = ref.chain(s + 2 * e * v * h, links)
    return np.array([[float(e * (-3 * a[k] + 4 * b_[k] - c[k]) / (2 * h)) for k in range(2)]
                     for a, b_, c in zip(c0, c1, c2)])


LINKS = BenchGeometry().link_lengths()


@pytest.fixture(scope='module')
def coil_ref():
    return RefPath(0.55, theta0=32 * mp.pi)


@pytest.fixture(scope='module')
def turn_ref():
    return RefPath(1.7, radius=4.5, ratio=2.0)


def _assert_matches(scenario, ref, t):
    """Assert the chain of ``scenario`` at t: positions, velocities, speeds as mpmath ``ref``'s."""
    state = scenario.state(np.array([t]))
    assert np.max(np.abs(state.positions[:, 0] - _as_float(ref.chain(t, LINKS)))) <= TOL_POS
    vel = _velocity(ref, t, 1.0, LINKS)
    assert np.max(np.abs(state.velocities[:, 0] - vel)) <= TOL_SPEED
    assert np.max(np.abs(state.speeds[:, 0] - np.linalg.norm(vel, axis=-1))) <= TOL_SPEED


@pytest.mark.parametrize('t', [0.0, 61.7, 123.4, 212.9, 300.0])
def test_coil_in_against_mpmath(coil_ref, t):
    _assert_matches(coil_in(), coil_ref, t)


@pytest.mark.parametrize('t', [-100.0, -3.3, 6.5, 11.2, 15.3, 100.0])
def test_turnaround_against_mpmath(turn_ref, t):
    _assert_matches(turnaround(), turn_ref, t)


def test_turnaround_samples_cover_every_segment():
    state = turnaround().state(np.array([-100.0, -3.3, 6.5, 11.2, 15.3, 100.0]))
    assert set(np.unique(state.segments)) == {0, 1, 2, 3}
    # some links straddle the S-curve's joints (checked by the reference too)
    assert np.any(state.segments[:-1] != state.segments[1:])


def test_turnaround_at_joint_one_sided(turn_ref):
    """At t = 0 the head is on the spiral/arc joint: one-sided differences from both sides."""
    state = turnaround().state(np.array([0.0]))
    ref = _as_float(turn_ref.chain(0, LINKS))
    assert np.max(np.abs(state.positions[:, 0] - ref)) <= TOL_POS
    for side in (-1, 1):
        vel = _velocity(turn_ref, 0, 1.0, LINKS, one_sided=side)
        assert np.max(np.abs(state.velocities[:, 0] - vel)) <= TOL_SPEED


def solve_chain(route, s_head, links):
    """Arc lengths (H, T) of the handles placed by the global Newton and its certificates."""
    return place_chain(route, s_head, links).s


def link_by_link(route, s_head, links):
    """Arc lengths (H, T) of the certified walk, link by link: the global Newton's fallback."""
    s_head = np.asarray(s_head, dtype=float)
    return chain._sequential(route, s_head, np.asarray(links, dtype=float), 0,
                             np.arange(s_head.size))


@pytest.mark.parametrize('pitch,times', [(0.55, [0.0, 200.0, 412.0]), (0.45, [10.0, 250.0]),
                                         (1.0, [0.0, 300.0])])
def test_global_newton_matches_link_by_link(pitch, times):
    """The fast solver against the certified link-by-link one (sphere tracing + Newton)."""
    scenario = coil_in(pitch=pitch)
    s_head = scenario.head_s(np.array(times))
    fast = solve_chain(scenario.route, s_head, LINKS)
    slow = link_by_link(scenario.route, s_head, LINKS)
    assert fast.shape == slow.shape == (224, len(times))
    assert np.max(np.abs(fast - slow)) < 1e-10


def test_turnaround_window_matches_link_by_link():
    scenario = turnaround(pitch=1.7)
    s_head = scenario.head_s(np.linspace(-100.0, 100.0, 41))
    fast = solve_chain(scenario.route, s_head, LINKS)
    slow = link_by_link(scenario.route, s_head, LINKS)
    assert np.max(np.abs(fast - slow)) < 1e-10


@pytest.mark.parametrize('make,times', [
    # head just past the S-curve, the head link longer than arc2's diameter: the global Newton
    # cycles for handle 1, which is then placed link by link and the rest solved again
    (lambda: turnaround(pitch=2.5, radius_ratio=3.0), [13.0, 14.0, 14.5, 20.0]),
    # head a turn from the spiral centre: the first links wrap around it
    (lambda: coil_in(), [300.0, 440.0, 442.0]),
])
def test_hard_frames_fall_back_correctly(make, times):
    scenario = make()
    s_head = scenario.head_s(np.array(times))
    fast = solve_chain(scenario.route, s_head, LINKS)
    slow = link_by_link(scenario.route, s_head, LINKS)
    assert np.max(np.abs(fast - slow)) < 1e-10


def test_nearest_root_brute_force():
    """Densely sample the path between neighbours: the chord stays below the link before it."""
    scenario = turnaround()
    s = solve_chain(scenario.route, scenario.head_s(np.array([-40.0, 8.0, 14.0])), LINKS)
    for j in range(s.shape[1]):
        front = scenario.route.position(s[:-1, j])
        frac = np.linspace(0.0, 1.0, 400, endpoint=False)[:, None]
        between = s[:-1, j] - frac * (s[:-1, j] - s[1:, j])      # (400, 223) arc offsets
        chord = np.linalg.norm(scenario.route.position(between) - front, axis=-1)
        assert np.all(chord < LINKS + 1e-12)
        # and strictly increasing along the offset up to the rear handle
        assert np.all(np.diff(chord, axis=0) > 0.0)


def test_scalar_head_and_shapes():
    scenario = coil_in()
    head = float(scenario.head_s(5.0))
    s = solve_chain(scenario.route, head, LINKS)
    assert s.shape == (224, 1)
    assert s[0, 0] == head and np.all(np.diff(s[:, 0]) < 0)
    table = solve_chain(scenario.route, np.array([head, head + 1.0]), LINKS)
    assert table.shape == (224, 2)
    assert np.allclose(table[:, 0], s[:, 0], atol=1e-12)
    placement = place_chain(scenario.route, np.array([head]), LINKS)
    assert placement.positions.shape == (224, 1, 2)
    assert np.allclose(np.linalg.norm(placement.tangents, axis=-1), 1.0)


def test_handle_speeds_signed_and_consistent():
    scenario = turnaround(head_speed=1.5)
    times = np.array([-50.0, 3.0, 12.5])
    placement, v = scenario.placement(times)
    assert v.shape == placement.s.shape
    assert np.allclose(v[0], 1.5)
    state = scenario.state(times)
    assert np.allclose(np.abs(v), state.speeds, rtol=0, atol=1e-12)
    # rigid links: the velocity components along every link agree at both ends
    u = state.positions[:-1] - state.positions[1:]
    along_front = np.einsum('ktj,ktj->kt', state.velocities[:-1], u)
    along_back = np.einsum('ktj,ktj->kt', state.velocities[1:], u)
    assert np.allclose(along_front, along_back, atol=1e-12)
    # the same places at 1 m/s, 1.5 times later: every speed a third less
    slow = turnaround(head_speed=1.0).placement(1.5 * times)[1]
    assert np.allclose(slow, v / 1.5, rtol=0, atol=1e-12)


def test_head_past_the_end_raises_and_the_scenario_holds_it_there():
    scenario = coil_in()
    with pytest.raises(ChainError, match='beyond the end'):
        place_chain(scenario.route, np.array([-100.0, 1.0]), LINKS)
    t_centre = -scenario.s_head0 / scenario.head_speed           # the head at the centre
    assert scenario.head_s(t_centre + 5.0) == scenario.route.s_max == 0.0
    speeds = scenario.placement(np.array([t_centre + 5.0]), 3)[1]
    assert np.all(speeds == 0.0)                                 # stopped there


def test_a_chain_longer_than_a_finite_spiral_lies_on_the_straight_behind_it():
    """Behind the first point the route goes on straight: every link there is a straight chord."""
    route = Route.from_pieces([SpiralSpec((0.0, 0.0), 0.55, 40.0, 30.0)])
    s = solve_chain(route, np.array([route.s_max]), LINKS)[:, 0]
    both = (s[1:] < 0.0) & (s[:-1] < 0.0)
    assert both.sum() > 200
    assert np.allclose(-np.diff(s)[both], LINKS[both], rtol=0, atol=1e-12)


@pytest.mark.parametrize('links', [np.array([1.0, -1.0]), np.array([math.nan]), np.array([]),
                                   np.ones((2, 2))])
def test_bad_links_raise(links):
    scenario = coil_in()
    with pytest.raises(ValueError):
        solve_chain(scenario.route, scenario.head_s(np.array([0.0])), links)


@pytest.mark.parametrize('s_head', [np.array([math.nan]), np.array([math.inf]), np.ones((2, 2))])
def test_bad_head_raises(s_head):
    scenario = coil_in()
    with pytest.raises(ValueError):
        solve_chain(scenario.route, s_head, LINKS)


@settings(max_examples=15, deadline=None, derandomize=True)
@given(pitch=st.floats(0.3, 3.0), radius=st.floats(2.0, 8.0), ratio=st.floats(0.3, 4.0),
       head=st.floats(2.0, 4.0), body=st.floats(1.0, 3.0), n=st.integers(2, 40),
       times=st.lists(st.floats(-60.0, 60.0), min_size=1, max_size=6))
def test_random_turnarounds_match_link_by_link(pitch, radius, ratio, head, body, n, times):
    """Random S-curves and benches: the fast solver equals the certified one, or both fail."""
    geo = BenchGeometry(head_length=head, body_length=body, n_benches=n)
    scenario = turnaround(pitch=pitch, turnaround_radius=radius, radius_ratio=ratio,
                          geometry=geo)
    s_head = scenario.head_s(np.array(times))
    links = geo.link_lengths()
    try:
        slow = link_by_link(scenario.route, s_head, links)
    except ChainError:
        with pytest.raises(ChainError):
            solve_chain(scenario.route, s_head, links)
        return
    fast = solve_chain(scenario.route, s_head, links)
    assert np.max(np.abs(fast - slow)) < 1e-10


def test_tracing_certificate_rejects_a_farther_root():
    """One ring further out the chord crosses d again (growing): that root is not the nearest."""
    scenario = coil_in()
    path = scenario.route
    s_front = np.array([float(scenario.head_s(300.0))])
    front = path.position(s_front)
    sigma = np.linspace(0.01, 45.0, 200001)
    chord = np.linalg.norm(path.position(s_front - sigma) - front, axis=-1) - 1.65
    rising = np.flatnonzero((chord[:-1] < 0) & (chord[1:] >= 0))
    assert rising.size >= 2                      # the first crossing and one a ring later
    near, far = sigma[rising[0]], sigma[rising[1]]
    assert far > 20.0
    d = np.array([1.65])

    def exact(guess):
        # refine the crossing by bisection on the float chord, to ~1e-13 m
        lo, hi = guess - 1e-3, guess + 1e-3
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            c = np.linalg.norm(path.position(s_front - mid) - front, axis=-1)[0]
            lo, hi = (mid, hi) if c < 1.65 else (lo, mid)
        return 0.5 * (lo + hi)

    found = walk_back(path, s_front, front, d[0])
    assert found[0] == pytest.approx(s_front[0] - exact(near), abs=1e-9)
    assert abs(found[0] - (s_front[0] - exact(far))) > 20.0


@pytest.mark.parametrize('make,times', [(coil_in, [0.0, 150.0, 300.0]),
                                        (turnaround, [-100.0, 0.0, 7.0, 12.5, 100.0])])
def test_placement_agrees_with_the_path(make, times):
    """Positions / tangents from the Newton's polar forms equal the path's own at the same s."""
    scenario = make()
    placement = place_chain(scenario.route, scenario.head_s(np.array(times)), LINKS)
    assert np.allclose(placement.positions, scenario.route.position(placement.s),
                       rtol=0, atol=1e-12)
    assert np.allclose(placement.tangents, scenario.route.tangent(placement.s),
                       rtol=0, atol=1e-12)
    idx, param = scenario.route.native(placement.s)
    assert np.array_equal(idx, placement.row)
    assert np.allclose(param, placement.param, rtol=1e-13, atol=1e-12)


def test_no_frames_gives_empty_arrays():
    scenario = coil_in()
    s = solve_chain(scenario.route, np.array([]), LINKS)
    assert s.shape == (224, 0)


def test_long_windows_are_solved_in_chunks_alike():
    scenario = coil_in()
    times = np.linspace(0.0, 300.0, 2500)               # more frames than one Newton batch
    s = solve_chain(scenario.route, scenario.head_s(times), LINKS)
    pick = [0, 1023, 1024, 2047, 2048, 2499]
    again = solve_chain(scenario.route, scenario.head_s(times[pick]), LINKS)
    assert np.allclose(s[:, pick], again, rtol=0, atol=1e-12)
