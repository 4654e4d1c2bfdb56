"""
The coil-in limit against an independent high-precision computation and brute-force scans.

The reference places the chain on r = b theta again, in mpmath at 40 digits, with no code of
the kinematics or collision packages: head from the spiral arc length, each handle the nearest
point behind at its chord.  The first contact is the head bench's front outer corner reaching
the inner long edge of bench 8; its time is the root of that corner-to-edge distance.
"""

import math

from dragon_collision.contact_search import coil_in_limit, earliest_contact, min_clearance_over
from dragon_collision.rectangles import bench_rectangles
from dragon_collision.sat import sat_gap, signed_clearance
from dragon_kinematics.chain import ChainError
from dragon_kinematics.scenarios import coil_in
import mpmath as mp
import numpy as np
import pytest

PITCH = 0.55
HEAD, BODY, WIDTH, HOLE = 3.41, 2.20, 0.30, 0.275


@pytest.fixture(scope='module')
def limit():
    return coil_in_limit()


def _mp_handles(t, n_handles):
    """Handle points (x, y) at time t (s) on the coil-in, in mpmath."""
    b = mp.mpf(PITCH) / (2 * mp.pi)

    def arc(theta):
        return b / 2 * (theta * mp.sqrt(1 + theta ** 2) + mp.asinh(theta))

    def point(theta):
        return mp.matrix([b * theta * mp.cos(theta), b * theta * mp.sin(theta)])

    target = arc(32 * mp.pi) - t            # head speed 1 m/s, moving inward
    theta = mp.findroot(lambda th: arc(th) - target, mp.sqrt(2 * target / b))
    thetas = [theta]
    links = [mp.mpf(HEAD) - 2 * mp.mpf(HOLE)] + [mp.mpf(BODY) - 2 * mp.mpf(HOLE)] * 300
    for k in range(n_handles - 1):
        front = point(thetas[-1])
        d = links[k]

        def chord(th):
            return mp.norm(point(th) - front) - d
        # The nearest root behind: start from the arc-length estimate (the chord is shorter
        # than the arc, so the root lies just beyond it) and check nothing lies in between.
        guess = thetas[-1] + d / (b * mp.sqrt(1 + thetas[-1] ** 2))
        root = mp.findroot(chord, guess)
        assert root > thetas[-1]
        for frac in (0.25, 0.5, 0.75, 0.95):
            assert chord(thetas[-1] + frac * (root - thetas[-1])) < 0
        thetas.append(root)
    return [point(th) for th in thetas]


def _mp_corner_to_edge(t):
    """Signed distance (m) of the head's front outer corner from bench 8's inner long edge."""
    p = _mp_handles(t, 10)

    def frame(k, length):
        u = (p[k + 1] - p[k]) / mp.norm(p[k + 1] - p[k])
        v = mp.matrix([-u[1], u[0]])
        return (p[k] + p[k + 1]) / 2, u, v, mp.mpf(length) / 2
    c0, u0, v0, l0 = frame(0, HEAD)
    c8, u8, v8, l8 = frame(8, BODY)
    corner = c0 - l0 * u0 - mp.mpf(WIDTH) / 2 * v0
    rel = corner - c8
    along = rel[0] * u8[0] + rel[1] * u8[1]
    assert abs(along) < l8 - 0.1           # the corner meets the edge, not its end
    return rel[0] * v8[0] + rel[1] * v8[1] - mp.mpf(WIDTH) / 2


def test_limit_time_matches_mpmath_root(limit):
    with mp.workdps(40):
        root = mp.findroot(_mp_corner_to_edge, (mp.mpf(412.47), mp.mpf(412.48)),
                           solver='secant')
        assert abs(_mp_corner_to_edge(root)) < mp.mpf(10) ** -30
        assert (limit.bench_a, limit.bench_b) == (0, 8)
        assert limit.time == pytest.approx(float(root), abs=1e-6)
        # Just before the root the pair is apart, just after it overlaps (a crossing).
        assert _mp_corner_to_edge(root - mp.mpf('1e-4')) > 0 > _mp_corner_to_edge(root + 1e-4)
        assert limit.clearance_rate < 0.0


def test_state_matches_mpmath_chain(limit):
    with mp.workdps(30):
        positions = limit.state.positions[:, 0]
        reference = _mp_handles(mp.mpf(limit.time), 12)
        for k, point in enumerate(reference):
            assert positions[k] == pytest.approx([float(point[0]), float(point[1])], abs=1e-9)


def _with_sat_gaps(rects, first, second, gap):
    """
    Brute force over every non-adjacent pair at every time: a lower bound of the clearance.

    Takes the all-pairs bounding-circle gaps (``circle_gaps``; positive circle gaps are
    positive lower bounds) and puts the SAT gap (same sign as the clearance) wherever the
    circles are within 5 cm (so that the small values reported are SAT gaps).  Returns
    (gap (T, pairs), (first, second)).
    """
    t, j = np.nonzero(gap <= 0.05)
    gap[t, j] = sat_gap(rects.take((t, first[j])), rects.take((t, second[j])))
    return gap, (first, second)


def test_brute_force_scan_finds_nothing_earlier(limit, circle_gaps):
    scenario = coil_in()
    # 8 s before the limit at 20 ms, covering the sub-millimetre near miss around 409.8 s.
    times = np.linspace(limit.time - 8.0, limit.time - 1e-6, 401)
    gap, (first, second) = _with_sat_gaps(*circle_gaps(scenario, times))
    assert gap.min() > 0.0
    # The near miss is real: under a millimetre, 2.6 s earlier, another pair.
    early = times < limit.time - 1.0
    k = np.unravel_index(np.argmin(gap[early]), gap[early].shape)
    assert gap[early][k] < 1e-3 and (first[k[1]], second[k[1]]) == (0, 11)
    just_after = np.array([limit.time + 1e-6, limit.time + 1e-3])
    after, _ = _with_sat_gaps(*circle_gaps(scenario, just_after))
    hit = np.flatnonzero((after <= 0.0).any(axis=0))
    assert [(first[j], second[j]) for j in hit] == [(0, 8)]


def test_near_miss_and_least_clearance():
    # Exact clearance on a 0.5 ms grid around the near miss: under a millimetre for about a
    # second, so a 1 mm pad would call it a contact; min_clearance_over must find the same.
    scenario = coil_in()
    times = np.linspace(409.0, 410.6, 3201)
    positions = np.moveaxis(scenario.state(times).positions, 0, -2)
    rects = bench_rectangles(positions, scenario.geometry)
    near = signed_clearance(rects.take((slice(None), 0)), rects.take((slice(None), 11)))
    assert 0.0 < near.min() < 1e-3
    assert near[0] > 5e-3 and near[-1] > 5e-3
    least = min_clearance_over(scenario, 405.0, 411.0, tol=1e-6)
    assert (least.bench_a, least.bench_b) == (0, 11)
    assert least.lower_bound <= near.min() + 1e-12
    assert least.value == pytest.approx(near.min(), abs=2e-6)
    assert least.time == pytest.approx(times[np.argmin(near)], abs=0.01)


def test_earliest_contact_on_a_window_and_other_speed(limit):
    scenario = coil_in()
    event = earliest_contact(scenario, 405.0, 420.0)
    assert event.time == pytest.approx(limit.time, abs=1e-7)
    assert earliest_contact(scenario, 405.0, 412.0) is None
    # Twice the head speed: the same geometry is reached in half the time.
    fast = coil_in_limit(head_speed=2.0)
    assert fast.time == pytest.approx(limit.time / 2.0, abs=1e-6)
    assert (fast.bench_a, fast.bench_b) == (0, 8)


def test_narrow_pitch_touches_at_the_start():
    # Rings closer than a bench width overlap from the first instant.
    event = coil_in_limit(pitch=0.29)
    assert event.time == 0.0


def test_bad_arguments():
    with pytest.raises(ValueError):
        coil_in_limit(pitch=-0.55)
    with pytest.raises(ValueError):
        coil_in_limit(pitch=float('nan'))
    with pytest.raises(ValueError):
        coil_in_limit(head_speed=0.0)
    scenario = coil_in()
    with pytest.raises(ValueError, match='t_start < t_end'):
        earliest_contact(scenario, 10.0, 5.0)
    with pytest.raises(ValueError, match='finite'):
        earliest_contact(scenario, 0.0, math.inf)
    # past the spiral centre the head stops there and the chain with it (every handle the
    # first point walking back, the head bench across the empty inner rings): no contact
    assert earliest_contact(scenario, 450.0, 460.0) is None
    held = scenario.state(np.array([450.0, 460.0]))
    assert np.allclose(held.positions[0], 0.0, atol=1e-12) and (held.speeds == 0.0).all()
    assert np.allclose(np.hypot(*held.positions[1, 0]), 2.86, rtol=0, atol=1e-12)


@pytest.mark.parametrize('pitch', [0.45, 0.6])
def test_other_pitches_by_brute_force(pitch, circle_gaps):
    limit = coil_in_limit(pitch=pitch)
    scenario = coil_in(pitch=pitch)
    times = np.linspace(limit.time - 3.0, limit.time - 1e-6, 151)
    gap, (first, second) = _with_sat_gaps(*circle_gaps(scenario, times))
    assert gap.min() > 0.0
    after, _ = _with_sat_gaps(*circle_gaps(scenario, np.array([limit.time + 1e-6])))
    hit = [(first[j], second[j]) for j in np.flatnonzero(after[0] <= 0.0)]
    assert hit == [(limit.bench_a, limit.bench_b)]


def test_no_contact_up_to_the_centre_is_an_answer_with_the_time_the_head_gets_there():
    """Pitch 10 m at 100 m/s: NoContact; the head's arc length to the centre over its speed."""
    from dragon_collision.contact_search import NoContact
    with pytest.raises(NoContact, match='no contact before the head reaches the spiral centre'
                       ) as answer:
        coil_in_limit(pitch=10.0, head_speed=100.0)
    b, theta = mp.mpf(10) / (2 * mp.pi), 32 * mp.pi     # r = b theta, the head at 32 pi
    arc = b / 2 * (theta * mp.sqrt(1 + theta ** 2) + mp.asinh(theta))
    assert answer.value.until_s == pytest.approx(float(arc / 100), rel=1e-12)
    assert isinstance(answer.value, ChainError)     # callers that want a contact still fail


def test_wide_pitch_reaches_the_centre_without_contact():
    # Either the head gets to the centre or the chain stops being placeable near it first.
    with pytest.raises(ChainError, match='no contact'):
        coil_in_limit(pitch=0.7)
