"""Generic contact search: its inputs, its rate bounds, and contacts checked by brute force."""

from dragon_collision._moving_benches import sample_frames
from dragon_collision._search_grid import COARSE_TRAVEL
from dragon_collision._step_bound import axis_lower_bound, AXIS_TRAVEL, KAPPA, pair_values
from dragon_collision._step_bound import RATE_FLOOR, step_lower_bound, sup_over_step
from dragon_collision.contact_search import earliest_contact, min_clearance_over
from dragon_collision.rectangles import bench_rectangles
from dragon_collision.sat import sat_gap, signed_clearance
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.scenarios import coil_in, turnaround
import numpy as np
import pytest


def _gaps(scenario, times, first, second):
    positions = np.moveaxis(scenario.state(times).positions, 0, -2)
    rects = bench_rectangles(positions, scenario.geometry)
    return signed_clearance(rects.take((slice(None), first)), rects.take((slice(None), second)))


@pytest.mark.parametrize('scenario, times', [
    (coil_in(), np.array([0.0, 200.0, 411.9])),
    (turnaround(), np.array([-100.0, -3.0, 0.0, 5.0, 12.0, 100.0]))])
def test_prefix_frames_equal_scenario_state(scenario, times):
    state = scenario.state(times)
    full = sample_frames(scenario, times)
    part = sample_frames(scenario, times, 20)
    positions = np.moveaxis(state.positions, 0, -2)
    rects = bench_rectangles(positions, scenario.geometry)
    assert np.allclose(full.rects.center, rects.center, atol=1e-12, rtol=0)
    assert np.allclose(part.rects.center, rects.center[:, :20], atol=1e-12, rtol=0)
    mid_v = 0.5 * (state.velocities[1:] + state.velocities[:-1])
    assert np.allclose(full.v_center, np.moveaxis(mid_v, 0, -2), atol=1e-12, rtol=0)


def _fine_check_of_step_bounds(scenario, t0, t1, coarse_step, near, all_pairs):
    """Compare the bounds used over coarse steps with the rates seen on a 100x finer grid."""
    coarse = np.arange(t0, t1 + 1e-9, coarse_step)
    fine = np.linspace(t0, coarse[-1], 100 * (len(coarse) - 1) + 1)
    cf, ff = sample_frames(scenario, coarse), sample_frames(scenario, fine)
    n = len(coarse) - 1
    # Point speeds and angular rates stay below their step bounds.
    for coarse_rate, fine_rate in ((cf.point_speed, ff.point_speed),
                                   (np.abs(cf.omega), np.abs(ff.omega))):
        sup = sup_over_step(coarse_rate[:-1], coarse_rate[1:])
        assert np.all(fine_rate[:-1].reshape(n, 100, -1).max(axis=1) <= sup)
    # Every bench stays inside its swept circle of the broad phase (centre part of it).
    c0, c1 = cf.rects.center[:-1], cf.rects.center[1:]
    h = np.diff(coarse)[:, None]
    chord = (c1 - c0) / h[..., None]
    dev = sup_over_step(np.hypot(*np.moveaxis(cf.v_center[:-1] - chord, -1, 0)),
                        np.hypot(*np.moveaxis(cf.v_center[1:] - chord, -1, 0)))
    allowed = 0.5 * np.hypot(*np.moveaxis(c1 - c0, -1, 0)) + 0.5 * h * dev
    fine_c = ff.rects.center[:-1].reshape(n, 100, -1, 2)
    offset = np.hypot(*np.moveaxis(fine_c - 0.5 * (c0 + c1)[:, None], -1, 0))
    assert np.all(offset.max(axis=1) <= allowed)
    # Clearance rate: the step bound alpha covers the finite differences of the exact
    # clearance of the closest pairs.
    first, second = all_pairs(scenario.geometry.n_benches)
    gap = sat_gap(cf.rects.take((slice(None), first)), cf.rects.take((slice(None), second)))
    close = gap.min(axis=0) < near
    first, second = first[close], second[close]
    assert len(first) > 10
    c = signed_clearance(ff.rects.take((slice(None), first)),
                         ff.rects.take((slice(None), second)))
    rate = np.abs(np.diff(c, axis=0)) / np.diff(fine)[:, None]
    worst = 0.0
    for i in range(len(coarse) - 1):
        ones = np.full(len(first), i)
        v0 = pair_values(cf, ones, first, second)
        v1 = pair_values(cf, ones + 1, first, second)
        alpha = np.minimum(np.minimum(sup_over_step(v0.delta_a, v1.delta_a),
                                      sup_over_step(v0.delta_b, v1.delta_b)),
                           sup_over_step(v0.speed, v1.speed))
        ratio = rate[100 * i:100 * (i + 1)].max(axis=0) / alpha
        worst = max(worst, float(ratio.max()))
    assert worst < 1.0
    return worst


@pytest.mark.parametrize('scenario, t0, t1, samples, near', [
    (coil_in(), 410.0, 412.4, 481, 0.3), (turnaround(), -10.0, 40.0, 2001, 0.5),
    (turnaround(pitch=1.0), 0.0, 13.5, 1001, 0.5)])
def test_clearance_rate_is_below_the_relative_corner_speed(scenario, t0, t1, samples, near,
                                                           all_pairs):
    """|dc/dt| = |n . w(p*)| <= min(delta_A, delta_B): finite differences on a fine grid."""
    fine = np.linspace(t0, t1, samples)
    ff = sample_frames(scenario, fine)
    first, second = all_pairs(scenario.geometry.n_benches)
    every = ff.rects.take(slice(None, None, 100))
    gap = sat_gap(every.take((slice(None), first)), every.take((slice(None), second)))
    first, second = first[gap.min(axis=0) < near], second[gap.min(axis=0) < near]
    c = signed_clearance(ff.rects.take((slice(None), first)),
                         ff.rects.take((slice(None), second)))
    rate = np.abs(np.diff(c, axis=0)) / np.diff(fine)[:, None]
    n = len(fine)
    values = pair_values(ff, np.repeat(np.arange(n), len(first)), np.tile(first, n),
                         np.tile(second, n))
    delta = np.minimum(values.delta_a, values.delta_b).reshape(n, -1)
    ratio = rate / (np.maximum(delta[:-1], delta[1:]) + 1e-12)     # round-off when rigid
    # Tight (the bound is reached when w points along the normal) but never exceeded.
    assert 0.8 < ratio.max() < 1.0


def test_rate_bounds_hold_near_the_coil_in_limit(all_pairs):
    assert _fine_check_of_step_bounds(coil_in(), 400.0, 412.0, COARSE_TRAVEL, 0.3,
                                      all_pairs) < 0.7


def test_rate_bounds_hold_through_the_turnaround(all_pairs):
    assert _fine_check_of_step_bounds(turnaround(), -6.0, 26.0, COARSE_TRAVEL, 1.0,
                                      all_pairs) < 0.7


def test_sampled_lower_bound_is_below_the_fine_minimum():
    scenario = coil_in()
    coarse = np.arange(400.0, 412.01, 1.0)
    cf = sample_frames(scenario, coarse)
    first, second = np.array([0, 0, 0]), np.array([8, 10, 11])
    fine = np.linspace(400.0, 412.0, 1201)
    c = _gaps(scenario, fine, first, second)
    for i in range(len(coarse) - 1):
        ones = np.full(3, i)
        v0 = pair_values(cf, ones, first, second)
        v1 = pair_values(cf, ones + 1, first, second)
        low = step_lower_bound(v0, v1, np.ones(3))
        assert np.all(low <= c[100 * i:100 * (i + 1) + 1].min(axis=0) + 1e-15)


def test_turnaround_default_window_is_contact_free(circle_gaps):
    scenario = turnaround()
    assert earliest_contact(scenario, -100.0, 100.0) is None
    least = min_clearance_over(scenario, -100.0, 100.0, tol=1e-4)
    assert least.value > 0.0 and least.lower_bound > 0.0
    # Brute force on a 2 s grid and a 5 ms grid about the minimum: nothing below it.
    times = np.concatenate([np.linspace(-100.0, 100.0, 101),
                            np.linspace(least.time - 0.5, least.time + 0.5, 201)])
    rects, first, second, gap = circle_gaps(scenario, times)
    t, j = np.nonzero(gap <= least.value)
    exact = signed_clearance(rects.take((t, first[j])), rects.take((t, second[j])))
    assert exact.min() >= least.lower_bound
    assert exact.min() == pytest.approx(least.value, abs=2e-3)


def test_turnaround_contact_of_a_tight_pitch_by_brute_force(circle_gaps):
    scenario = turnaround(pitch=1.0)
    event = earliest_contact(scenario, -100.0, 100.0)
    assert event is not None and not event.grazing
    a, b = event.bench_a, event.bench_b
    before = _gaps(scenario, np.array([event.time - 1e-6]), np.array([a]), np.array([b]))
    after = _gaps(scenario, np.array([event.time + 1e-6]), np.array([a]), np.array([b]))
    assert before[0] > 0.0 > after[0]
    # All pairs on a 10 ms grid over the 5 s up to the contact: no other overlap earlier.
    times = np.linspace(event.time - 5.0, event.time - 1e-6, 501)
    rects, first, second, gap = circle_gaps(scenario, times)
    t, j = np.nonzero(gap <= 0.0)
    assert sat_gap(rects.take((t, first[j])), rects.take((t, second[j]))).min() > 0.0
    assert event.state.positions.shape == (scenario.geometry.n_handles, 1, 2)


def test_contact_at_the_start_is_reported_at_the_start():
    scenario = coil_in()
    event = earliest_contact(scenario, 413.0, 420.0)
    assert event.time == 413.0 and (event.bench_a, event.bench_b) == (0, 8)


def test_bad_windows_and_tolerances():
    scenario = coil_in()
    for window in ((5.0, 5.0), (float('nan'), 1.0), (0.0, float('inf')), ('0', 1.0)):
        with pytest.raises(ValueError):
            earliest_contact(scenario, *window)
        with pytest.raises(ValueError):
            min_clearance_over(scenario, *window)
    with pytest.raises(ValueError, match='time_tol'):
        earliest_contact(scenario, 0.0, 1.0, time_tol=0.0)
    with pytest.raises(ValueError, match='tol'):
        min_clearance_over(scenario, 0.0, 1.0, tol=-1.0)


def test_least_clearance_of_an_overlap_against_a_fine_grid():
    scenario = coil_in()
    least = min_clearance_over(scenario, 412.0, 413.0, tol=1e-6)
    assert (least.bench_a, least.bench_b) == (0, 8)
    times = np.linspace(412.0, 413.0, 2001)
    c = _gaps(scenario, times, np.array([0]), np.array([8]))[:, 0]
    assert least.value < 0.0 and least.lower_bound <= c.min() + 1e-12
    assert least.value == pytest.approx(c.min(), abs=2e-6)


@pytest.mark.parametrize('scenario, window', [
    (coil_in(), (0.0, 420.0)), (coil_in(pitch=0.45), (0.0, 230.0)),
    (turnaround(pitch=1.0), (-100.0, 100.0)), (coil_in(head_speed=1.7), (200.0, 260.0)),
    # A short head bench: the first contact is bench 1's, the row the reduction adds.
    (coil_in(geometry=BenchGeometry(head_length=1.0)), (0.0, 430.0))])
def test_reduced_earliest_contact_equals_the_all_pairs_search(scenario, window):
    fast = earliest_contact(scenario, *window)
    full = earliest_contact(scenario, *window, use_repeats=False)
    assert fast is not None and full is not None
    assert (fast.bench_a, fast.bench_b) == (full.bench_a, full.bench_b)
    assert fast.time == pytest.approx(full.time, abs=1e-9)


@pytest.mark.parametrize('scenario, window', [
    (coil_in(), (380.0, 412.0)), (turnaround(), (-100.0, 100.0)),
    (coil_in(geometry=BenchGeometry(head_length=1.0)), (400.0, 423.0))])
def test_reduced_least_clearance_equals_the_all_pairs_search(scenario, window):
    fast = min_clearance_over(scenario, *window, tol=1e-7)
    full = min_clearance_over(scenario, *window, tol=1e-7, use_repeats=False)
    assert (fast.bench_a, fast.bench_b) == (full.bench_a, full.bench_b)
    assert fast.value == pytest.approx(full.value, abs=2e-7)


def _axis_values(scenario, times, first, second):
    """pair_values of pairs (first, second) at every time: (T, N) frames of PairValues."""
    frames = sample_frames(scenario, times)
    n, m = len(times), len(first)
    return pair_values(frames, np.repeat(np.arange(n), m), np.tile(first, n),
                       np.tile(second, n)), n, m


NEAR_PITCH = 0.4503374637  # just above the minimal pitch: (0, 19) passes 7e-8 m apart


@pytest.mark.parametrize('scenario, t', [
    (coil_in(), 300.0), (coil_in(), 412.4), (turnaround(), -3.0), (turnaround(), 5.0),
    (coil_in(pitch=NEAR_PITCH, theta0=32 * np.pi), 216.34)])
def test_axis_rates_are_the_time_derivatives_of_the_axis_gaps(scenario, t):
    """Closed-form d g_k / d t against central differences of the gaps (h = 1e-6 s)."""
    first, second = np.array([0, 0, 0, 3, 10, 1]), np.array([8, 19, 30, 20, 40, 50])
    h = 1e-6
    values, n, m = _axis_values(scenario, np.array([t - h, t, t + h]), first, second)
    gaps = values.axis_gap.reshape(n, m, 4)
    rates = values.axis_rate.reshape(n, m, 4)[1]
    assert np.allclose(values.clearance.reshape(n, m), gaps.max(axis=-1), atol=0, rtol=0)
    central = (gaps[2] - gaps[0]) / (2 * h)
    assert np.abs(rates).max() > 0.1
    assert np.allclose(central, rates, atol=1e-7, rtol=0)


@pytest.mark.parametrize('scenario, t0, t1, near', [
    (coil_in(), 411.9, 412.47, 0.05),
    (coil_in(pitch=NEAR_PITCH, theta0=32 * np.pi), 216.29, 216.39, 0.01),
    (turnaround(), -0.25, 0.25, 1.0),          # the head enters the first arc at t = 0
    (turnaround(), 13.6, 14.1, 0.4)])          # the closest pass of the default turnaround
def test_axis_bound_holds_on_short_steps_near_the_closest_passes(scenario, t0, t1, near,
                                                                 all_pairs):
    """
    On steps of AXIS_TRAVEL, 100 times finer: |g_k'| stays below beta, the bound below c.

    The steps are as long as the axis bound allows at the pair's largest point speeds, the
    pairs those that come within ``near`` (m) of each other.
    """
    coarse = np.linspace(t0, t1, 41)
    first, second = all_pairs(scenario.geometry.n_benches)
    gap = sat_gap(sample_frames(scenario, coarse).rects.take((slice(None), first)),
                  sample_frames(scenario, coarse).rects.take((slice(None), second)))
    close = gap.min(axis=0) < near
    first, second = first[close], second[close]
    assert 0 < len(first) < 40
    speed = _axis_values(scenario, coarse, first, second)[0].speed.max()
    h = AXIS_TRAVEL / speed
    grid = np.arange(t0, t1, h)
    fine = np.linspace(grid[0], grid[-1], 100 * (len(grid) - 1) + 1)
    cv, n, m = _axis_values(scenario, grid, first, second)
    fv, nf, _ = _axis_values(scenario, fine, first, second)
    fine_gap = fv.axis_gap.reshape(nf, m, 4)
    fine_rate = np.abs(np.diff(fine_gap, axis=0)) / np.diff(fine)[:, None, None]
    exact = _gaps(scenario, fine, first, second)
    worst = 0.0
    for i in range(n - 1):
        v0, v1 = cv.take(slice(i * m, (i + 1) * m)), cv.take(slice((i + 1) * m, (i + 2) * m))
        r0, r1 = v0.axis_rate, v1.axis_rate
        beta = KAPPA * np.maximum(np.abs(r0), np.abs(r1)) + 2 * np.abs(r1 - r0) + RATE_FLOOR
        seen = fine_rate[100 * i:100 * (i + 1)].max(axis=0)
        worst = max(worst, float((seen / beta).max()))
        low = axis_lower_bound(v0, v1, np.full(m, grid[i + 1] - grid[i]))
        assert np.all(low <= exact[100 * i:100 * (i + 1) + 1].min(axis=0) + 1e-12)
    print("worst |g_k'| / beta on steps of %.2g s: %.3f" % (h, worst))
    assert worst < 0.7
