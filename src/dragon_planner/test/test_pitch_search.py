"""
Minimal pitch: the search against an independent chain, shapely rectangles and brentq.

The reference chain here is written from scratch (numpy Newton on the spiral chord equation
in theta), the rectangles are shapely polygons, and the pair clearance is the shapely distance
(or -sqrt(overlap area), continuous through zero, when they overlap); brentq on its minimum
over time gives the threshold pitch without the kinematics, the collision code or the line
searches.
"""

import math

from dragon_planner.pitch_margin import coil_in_duration, final_clearance, pitch_feasibility
from dragon_planner.pitch_margin import pitch_margin
from dragon_planner.pitch_search import DEFAULT_BRACKET, search_pitch
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar
from shapely.geometry import Polygon

LINKS = np.array([2.86] + [1.65] * 222)
THETA0 = 32.0 * math.pi


def _arc(theta, b):
    return 0.5 * b * (theta * np.sqrt(1.0 + theta * theta) + np.arcsinh(theta))


def reference_handles(pitch, t, n_handles):
    """Handle positions (n_handles, 2) at time t (s, head at 1 m/s from theta = 32 pi)."""
    b = pitch / (2.0 * math.pi)
    target = _arc(THETA0, b) - t
    theta = math.sqrt(2.0 * target / b)
    for _ in range(60):
        theta -= (_arc(theta, b) - target) / (b * math.sqrt(1.0 + theta * theta))
    thetas = [theta]
    for d in LINKS[:n_handles - 1]:
        tk = thetas[-1]
        x = tk + d / (b * math.sqrt(1.0 + tk * tk))     # arc = chord guess: below the root
        for _ in range(60):
            f = b * b * (x * x + tk * tk - 2.0 * x * tk * math.cos(x - tk)) - d * d
            fp = b * b * (2.0 * x - 2.0 * tk * math.cos(x - tk) + 2.0 * x * tk * math.sin(x - tk))
            x -= f / fp
        thetas.append(x)
    th = np.array(thetas)
    return (b * th)[:, None] * np.stack([np.cos(th), np.sin(th)], axis=1)


def bench_polygon(front, rear, offset=0.275, half_width=0.15):
    u = (front - rear) / np.linalg.norm(front - rear)
    n = np.array([-u[1], u[0]])
    f, r = front + offset * u, rear - offset * u
    return Polygon([f + half_width * n, f - half_width * n, r - half_width * n,
                    r + half_width * n])


def signed_gap(a, b):
    """Distance between the polygons, or -sqrt(overlap area) (continuous through 0)."""
    if a.intersects(b):
        return -math.sqrt(a.intersection(b).area)
    return a.distance(b)


def pair_gap(pitch, t, i, j):
    p = reference_handles(pitch, t, j + 2)
    return signed_gap(bench_polygon(p[i], p[i + 1]), bench_polygon(p[j], p[j + 1]))


@pytest.fixture(scope='module')
def answer():
    return search_pitch()


def test_default_search_brackets_the_threshold(answer):
    assert answer.method == 'illinois' and answer.check == 'whole_path'
    assert answer.upper - answer.lower <= 1e-6
    # The root finder answers the certified-feasible end, in a handful of evaluations.
    assert answer.pitch == answer.upper and answer.evaluations <= 8
    assert answer.lower_history[0] == DEFAULT_BRACKET[0]
    assert answer.upper_history[0] == DEFAULT_BRACKET[1]
    assert len(answer.lower_history) == answer.iterations + 1
    assert answer.evaluations >= answer.iterations
    # The stopping contact: the head bench against a bench of the next ring out, shortly
    # before the head reaches the circle (not at the end: see test_end_only_check_is_wrong).
    limit = answer.limiting
    assert not limit.feasible and (limit.bench_a, limit.bench_b) == (0, 19)
    assert 0.0 < limit.contact_time < limit.duration - 1.0
    below = pitch_feasibility(answer.pitch - 1e-6)
    above = pitch_feasibility(answer.pitch + 1e-6)
    assert not below.feasible and above.feasible


def test_threshold_against_independent_brentq(answer):
    """Root by brentq of the reference (0, 19) clearance, minimised over time near contact."""
    t_c = answer.limiting.contact_time

    def least_gap(p):
        res = minimize_scalar(lambda t: pair_gap(p, t, 0, 19), bounds=(t_c - 1.5, t_c + 1.5),
                              method='bounded', options={'xatol': 1e-7})
        return res.fun

    root = brentq(least_gap, 0.4500, 0.4510, xtol=1e-9)
    assert root == pytest.approx(answer.pitch, abs=1e-6)
    # The certified-feasible end is placed just above the root (FEASIBLE_STEP of the
    # tolerance), the infeasible end well below it, where a contact is cheap to certify.
    assert 0.0 < answer.pitch - root < 0.2e-6
    assert root - answer.lower > 0.5e-6
    assert least_gap(answer.lower) < 0.0 < least_gap(answer.upper)


def test_the_paper_method_agrees_with_the_root_finder(answer):
    golden = search_pitch(method='improved_golden')
    assert golden.upper - golden.lower <= 1e-6 and golden.evaluations > answer.evaluations
    assert abs(golden.pitch - answer.pitch) <= 1e-6
    # Both final brackets hold the one threshold: they overlap.
    assert max(golden.lower, answer.lower) < min(golden.upper, answer.upper)
    assert golden.limiting.bench_a == answer.limiting.bench_a == 0
    assert golden.limiting.bench_b == answer.limiting.bench_b == 19


def test_margin_sign_is_the_feasibility_verdict(answer):
    for p in (0.42, 0.452, 0.55):
        margin = pitch_margin(p)
        assert margin.lower_bound <= margin.value
        verdict = pitch_feasibility(p)
        assert margin.certain and (margin.value > 0.0) == verdict.feasible
    # At the final bracket's ends the margins are within the tolerance (1e-3 m) of zero, and
    # their signs are proven all the same, in the same pass (the yes/no check agrees).
    upper, lower = pitch_margin(answer.upper), pitch_margin(answer.lower)
    assert upper.lower_bound < 0.0 < upper.value < 2e-7 and upper.certain
    assert -2e-6 < lower.value < 0.0 and lower.certain
    assert pitch_feasibility(answer.upper).feasible
    assert not pitch_feasibility(answer.lower).feasible
    # Near the threshold the margin is about the pitch's distance to it (ring spacing).
    root = answer.pitch
    for dp in (-1e-4, 1e-4):
        assert pitch_margin(root + dp).value == pytest.approx(dp, rel=0.05)


def test_brute_force_no_earlier_contact_near_the_head(answer):
    """
    All pairs among the first 60 benches on a 0.2 s grid over the last 40 s, at upper.

    Shapely on the reference chain: nothing touches at the feasible end of the bracket, and
    just below the threshold the (0, 19) pair touches at the reported contact time.
    """
    p = answer.upper
    duration = coil_in_duration(p)
    for t in np.arange(duration - 40.0, duration + 1e-9, 0.2):
        h = reference_handles(p, t, 61)
        polys = [bench_polygon(h[k], h[k + 1]) for k in range(60)]
        for i in range(0, 20):
            for j in range(i + 2, 60):
                if polys[i].distance(polys[j]) <= 0.0:
                    raise AssertionError(f'contact {i}-{j} at t = {t} for pitch {p}')
    # The reported first contact is a zero of the reference clearance of its pair.
    low = answer.limiting
    assert abs(pair_gap(low.pitch, low.contact_time, 0, 19)) < 1e-8


def test_the_default_bracket_is_monotone(answer):
    """On a grid over the bracket: infeasible up to the answer, feasible from it on."""
    pitches = np.linspace(DEFAULT_BRACKET[0], DEFAULT_BRACKET[1], 11)
    verdicts = [pitch_feasibility(float(p)) for p in pitches]
    feasible = np.array([v.feasible for v in verdicts])
    contact_time = np.array([math.nan if v.contact_time is None else v.contact_time
                             for v in verdicts])
    first = int(np.argmax(feasible))
    assert 0 < first and feasible[first:].all() and not feasible[:first].any()
    assert pitches[first - 1] < answer.pitch < pitches[first]
    # Below ~0.40 m the chain already collides at t = 0; the contact comes later as p grows.
    assert contact_time[0] == 0.0
    infeasible = contact_time[~feasible]
    assert np.all(np.diff(infeasible[infeasible > 0.0]) > 0.0)
    assert np.all(np.isnan(contact_time[feasible]))


@pytest.mark.parametrize('pitch', [0.35, 0.43, 0.46])
def test_tail_first_check_gives_the_same_verdict(pitch):
    chronological = pitch_feasibility(pitch)
    tail_first = pitch_feasibility(pitch, earliest=False)
    assert chronological.feasible == tail_first.feasible
    if not chronological.feasible:
        assert chronological.contact_time <= tail_first.contact_time <= tail_first.duration


def test_end_only_check_is_wrong_by_three_centimetres(answer):
    """Checking only the moment the head reaches the circle accepts colliding pitches."""
    end_only = search_pitch(check='end_only', method='bisection', tolerance=1e-6)
    gap = answer.pitch - end_only.pitch
    assert 0.025 < gap < 0.035
    whole = pitch_feasibility(end_only.upper)
    assert not whole.feasible and whole.contact_time < whole.duration
    # Independent sign of the final-moment clearance of the head bench vs the ring outside.
    for p, sign in ((end_only.lower, -1.0), (end_only.upper, 1.0)):
        h = reference_handles(p, coil_in_duration(p), 60)
        polys = [bench_polygon(h[k], h[k + 1]) for k in range(59)]
        least = min(signed_gap(polys[i], polys[j]) for i in range(20) for j in range(i + 2, 59))
        assert math.copysign(1.0, least) == sign
    assert final_clearance(end_only.upper) > 0.0 > final_clearance(end_only.lower)


def test_methods_agree_on_the_end_only_predicate():
    results = [search_pitch(check='end_only', method=m, tolerance=1e-7)
               for m in ('improved_golden', 'golden', 'bisection', 'illinois')]
    for r in results[1:]:
        assert abs(r.pitch - results[0].pitch) <= 1e-7
    evaluations = {r.method: r.evaluations for r in results}
    assert evaluations['bisection'] == math.ceil(math.log2(0.25 / 1e-7))
    assert evaluations['illinois'] < evaluations['bisection']


def test_coil_in_duration_against_quadrature():
    p, radius = 0.55, 4.5
    b = p / (2.0 * math.pi)
    length, _ = quad(lambda th: b * math.sqrt(1.0 + th * th), radius / b, THETA0,
                     epsabs=1e-12, limit=200)
    assert coil_in_duration(p, radius) == pytest.approx(length, abs=1e-9)
    assert coil_in_duration(0.25, 4.5) == 0.0            # 16 * 0.25 = 4 m: already inside


@pytest.mark.parametrize('kwargs, match', [
    ({'pitch_min': 0.55, 'pitch_max': 0.3}, 'inverted'),
    ({'pitch_min': -0.1}, 'pitch_min'),
    ({'pitch_max': float('nan')}, 'pitch_max'),
    ({'pitch_max': float('inf')}, 'pitch_max'),
    ({'tolerance': 0.0}, 'tolerance'),
    ({'tolerance': -1e-6}, 'tolerance'),
    ({'turnaround_radius': 0.0}, 'turnaround_radius'),
    ({'method': 'newton'}, 'unknown method'),
    ({'check': 'sometimes'}, 'unknown check'),
])
def test_bad_input_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        search_pitch(**kwargs)
