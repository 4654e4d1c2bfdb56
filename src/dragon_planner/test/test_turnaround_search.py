"""
The turnaround's arcs: the length law checked independently, and the searches on real designs.

The S-curve is rebuilt here in mpmath (30 digits) from its tangency conditions alone, and
measured a third way as a shapely polyline.  Contest question: with both tangent points on the
turnaround circle, can adjusting the arcs (keeping every tangency) shorten the curve?  No: the
length is the same for every radius ratio (tested across ratios in all three computations).
Moving the tangent points inward along the spirals does shorten it (length increasing in the
entry radius), as long as the benches do not collide (the GA tests).
"""

import math

from dragon_kinematics.scenarios import turnaround
from dragon_kinematics.turnaround_shape import turnaround_curve, TurnaroundShape
from dragon_planner import turnaround_design
from dragon_planner.genetic import GAConfig
from dragon_planner.turnaround_design import chain_jump, evaluate_design, s_curve_length
from dragon_planner.turnaround_search import plan_turnaround
from dragon_planner.turnaround_verdict import whole_motion_window
import mpmath as mp
import numpy as np
import pytest
from shapely.geometry import LineString

PITCH, RADIUS = 1.7, 4.5
RATIOS = [0.3, 0.5, 1.0, 2.0, 3.0, 7.0]


def shape(entry_radius, ratio):
    """Return the two-arc shape entering at ``entry_radius`` with R1 / R2 = ``ratio``."""
    return TurnaroundShape(entry_radius, (ratio,))


def s_curve(pitch, entry_radius, ratio):
    """Return the fitted two-arc turnaround."""
    return turnaround_curve(pitch, shape(entry_radius, ratio))


def mp_s_curve(pitch, entry_radius, ratio):
    """Return (A, C1, R1, P, C2, R2, length) in mpmath from the tangency conditions."""
    b = mp.mpf(pitch) / (2 * mp.pi)
    th = mp.mpf(entry_radius) / b
    a = b * th * mp.matrix([mp.cos(th), mp.sin(th)])
    d = mp.matrix([mp.cos(th) - th * mp.sin(th), mp.sin(th) + th * mp.cos(th)])
    t = -d / mp.norm(d)
    n = mp.matrix([t[1], -t[0]])
    # Unknown radius sum S from |C1 - C2| = R1 + R2 with C1 = A + R1 N, C2 = -A - R2 N.
    s_sum = mp.findroot(lambda s: mp.norm(2 * a + s * n) - s, mp.mpf(entry_radius))
    r2 = s_sum / (1 + mp.mpf(ratio))
    r1 = s_sum - r2
    c1, c2 = a + r1 * n, -a - r2 * n
    p = c1 + r1 * (c2 - c1) / s_sum

    def angle(u, v):
        return mp.acos((u[0] * v[0] + u[1] * v[1]) / (mp.norm(u) * mp.norm(v)))

    length = r1 * angle(a - c1, p - c1) + r2 * angle(p - c2, -a - c2)
    return a, c1, r1, p, c2, r2, t, length


def test_closed_form_length_is_ratio_free_and_matches_mpmath():
    closed = s_curve_length(PITCH, RADIUS)
    with mp.workdps(30):
        for ratio in RATIOS:
            a, c1, r1, p, c2, r2, t, length = mp_s_curve(PITCH, RADIUS, ratio)
            assert float(length) == pytest.approx(closed, abs=1e-12)
            # The tangency conditions the construction rests on, verified on the result.
            assert abs(r1 / r2 - ratio) < mp.mpf('1e-25')
            assert abs((a - c1)[0] * t[0] + (a - c1)[1] * t[1]) < mp.mpf('1e-25')
            assert abs((-a - c2)[0] * t[0] + (-a - c2)[1] * t[1]) < mp.mpf('1e-25')
            assert abs(mp.norm(c1 - c2) - (r1 + r2)) < mp.mpf('1e-25')
            curve = s_curve(PITCH, RADIUS, ratio)
            assert curve.total_length == pytest.approx(closed, abs=1e-11)
            assert curve.arcs[0].radius == pytest.approx(float(r1), abs=1e-11)
            assert np.allclose(curve.arcs[1].center, [float(c2[0]), float(c2[1])], atol=1e-11)
    assert closed == pytest.approx(13.621244906821, abs=1e-9)


@pytest.mark.parametrize('ratio', [0.5, 2.0, 5.0])
def test_shapely_polyline_length(ratio):
    curve = s_curve(PITCH, RADIUS, ratio)
    pts = [arc.point(np.linspace(0.0, arc.length, 20001)) for arc in curve.arcs]
    line = LineString(np.vstack(pts))
    assert line.length == pytest.approx(s_curve_length(PITCH, RADIUS), abs=1e-6)


def test_length_grows_with_the_entry_radius():
    """What changes the length is the entry point: dL/dr_e > 0 (mpmath derivative)."""
    radii = np.linspace(1.0, RADIUS, 15)
    lengths = [s_curve_length(PITCH, r) for r in radii]
    assert np.all(np.diff(lengths) > 0.0)
    with mp.workdps(30):
        for r in (1.5, 3.0, RADIUS):
            slope = mp.diff(lambda x: mp_s_curve(PITCH, x, 2.0)[-1], mp.mpf(r))
            assert slope > 2.5
            assert float(mp_s_curve(PITCH, r, 1.3)[-1]) == pytest.approx(
                s_curve_length(PITCH, r), abs=1e-12)


def test_default_request_answers_the_contest_question():
    """
    The default GA adjusts the arcs (ratio 1 ... 3) with the tangent points on the circle.

    Every design it tries has the contest length (some are penalised: at larger ratios the
    chain jumps), so it keeps the seeded contest curve (ratio 2): continuous and
    collision-free over the whole motion, and no shorter curve exists.
    """
    plan = plan_turnaround()
    assert plan.entry_radius == RADIUS and plan.radius_ratio == 2.0
    # Feasible and the length ratio-free: provably optimal, the GA is not needed.
    assert plan.seed_optimal and plan.generations == 0 and plan.evaluations == 1
    assert not plan.ratio_note and plan.verified and not plan.stopped
    assert plan.reference_length == pytest.approx(13.621244906821, abs=1e-9)
    assert np.allclose(plan.best_length, plan.reference_length, atol=1e-12)
    assert np.allclose(plan.best_fitness, plan.reference_length, atol=1e-12)
    assert plan.total_length == pytest.approx(plan.reference_length, abs=1e-9)
    assert plan.collision_free and not plan.can_shorten
    assert plan.checked_window[1] > 300.0           # verified until the tail is through
    assert plan.arcs[0].radius == pytest.approx(2.0 * plan.arcs[1].radius, rel=1e-12)
    assert plan.min_clearance > 0.1
    contest = evaluate_design(PITCH, shape(RADIUS, 2.0))
    assert contest.placeable and contest.continuous and contest.penalty == 0.0
    assert contest.min_clearance == pytest.approx(plan.min_clearance, abs=1e-12)


def test_moving_the_tangent_points_inward_shortens_it():
    """
    Ratio 1, entry in [3.5, 4.5] m: no constraint is active, the GA must reach the bound.

    (At ratio 1 the chain moves continuously for entry radii down to ~2.9 m and no benches
    touch, so the deterministic optimum is the bound's closed-form length.)
    """
    seen = []
    config = GAConfig(population=6, generations=4, elite=1, patience=10)
    plan = plan_turnaround(radius_ratio=1.0, entry_bounds=(3.5, RADIUS), ratio_bounds=(1.0, 1.0),
                           config=config,
                           on_generation=lambda g, length, fit: seen.append((g, length, fit)))
    assert plan.collision_free and plan.can_shorten
    assert plan.total_length == pytest.approx(s_curve_length(PITCH, plan.entry_radius), abs=1e-9)
    assert plan.total_length < plan.reference_length - 2.5
    assert plan.total_length - s_curve_length(PITCH, 3.5) < 0.05
    assert [g for g, _, _ in seen] == list(range(plan.generations))
    assert all(length <= fit + 1e-12 for _, length, fit in seen)
    assert list(plan.best_fitness) == [fit for _, _, fit in seen]
    assert len(plan.mean_fitness) == plan.generations
    assert all(m >= b for m, b in zip(plan.mean_fitness, plan.best_fitness))
    assert plan.arcs[0].radius == pytest.approx(plan.arcs[1].radius, rel=1e-12)


def test_chain_jump_detects_a_handle_leaping_along_the_path():
    """
    Entry 3 m, ratio 2: the head bench's rear handle jumps metres in one 0.05 s step.

    Independent of the s bookkeeping: its position moves ~30x farther than the head in the
    step found, while on the contest curve no handle ever moves more than 2x the head.
    """
    scenario = turnaround(PITCH, turnaround_radius=3.0, radius_ratio=2.0)
    jump, handle, t = chain_jump(scenario, (-10.0, 60.0))
    assert jump > 1.0 and handle == 1
    p = scenario.state(np.array([t, t + 0.05])).positions[handle]
    assert np.linalg.norm(p[1] - p[0]) > 30 * 0.05
    contest = turnaround(PITCH)
    smooth, _, _ = chain_jump(contest, (-100.0, 100.0))
    assert smooth < 0.002
    times = np.arange(-100.0, 100.0, 0.05)
    moves = np.linalg.norm(np.diff(contest.state(times).positions, axis=1), axis=-1)
    assert moves.max() < 2.0 * 0.05
    bad = evaluate_design(PITCH, shape(3.0, 2.0), window=(5.0, 15.0))
    assert not bad.continuous and bad.penalty == pytest.approx(1.0 + bad.max_jump, abs=1e-12)
    assert bad.fitness > 1000.0


@pytest.mark.parametrize('entry_radius, ratio', [(4.5, 2.0), (4.2, 2.0), (2.8, 1.0), (4.5, 3.0)])
def test_chain_jump_of_three_handles_equals_the_whole_chain_sampled(entry_radius, ratio):
    """Past repeat_time only handles 0-2 are sampled; the whole chain on the same grid agrees."""
    scenario = turnaround(PITCH, turnaround_radius=entry_radius, radius_ratio=ratio)
    window = (-10.0, 60.0)
    times = np.arange(window[0], window[1] + 0.025, 0.05)
    state = scenario.state(times)
    signed = np.einsum('htj,htj->ht', state.velocities, scenario.route.tangent(state.s))
    excess = np.abs(np.diff(state.s, axis=1) - 0.025 * (signed[:, 1:] + signed[:, :-1]))
    jump, _, t = chain_jump(scenario, window)
    assert jump == pytest.approx(excess.max(), rel=1e-9, abs=1e-12)
    assert t == pytest.approx(times[np.unravel_index(np.argmax(excess), excess.shape)[1]])


def test_penalties_for_contact_and_unplaceable_designs(monkeypatch):
    """The penalty logic, with the clearance search replaced by stubs."""
    from dragon_kinematics.chain import ChainError

    class Touching:
        value = -0.004
        lower_bound = -0.0041

    monkeypatch.setattr(turnaround_design, 'min_clearance_over', lambda *a, **k: Touching())
    hit = evaluate_design(PITCH, shape(RADIUS, 2.0))
    assert hit.placeable and hit.continuous and hit.min_clearance == -0.004
    assert hit.penalty == pytest.approx(0.004, abs=0.0)
    assert hit.fitness == pytest.approx(hit.length + 4.0, abs=1e-9)

    def cannot_place(*args, **kwargs):
        raise ChainError('no point behind at the chord')

    monkeypatch.setattr(turnaround_design, 'min_clearance_over', cannot_place)
    stuck = evaluate_design(PITCH, shape(RADIUS, 2.0))
    assert not stuck.placeable and stuck.penalty == 1.0
    assert stuck.fitness == pytest.approx(s_curve_length(PITCH, RADIUS) + 1000.0, abs=1e-9)


def test_should_stop_ends_early_with_the_best_so_far():
    plan = plan_turnaround(population=4, generations=10, entry_bounds=(4.0, RADIUS),
                           ratio_bounds=(2.0, 2.0), should_stop=lambda: True, verify=False,
                           method='ga')
    assert plan.stopped and plan.generations == 1 and len(plan.best_fitness) == 1
    assert plan.evaluations <= 4


def closed_form_length(pitch, radius):
    """R (pi - 2 atan(1 / theta)) / cos(atan(1 / theta)), theta = 2 pi R / pitch (mpmath)."""
    gamma = mp.atan(1 / (2 * mp.pi * mp.mpf(radius) / mp.mpf(pitch)))
    return float(mp.mpf(radius) * (mp.pi - 2 * gamma) / mp.cos(gamma))


def test_population_two_runs_the_ga():
    """D4: population 2 is valid; the tournament is sized to it (was: tournament_size 3)."""
    plan = plan_turnaround(population=2, generations=3, radius_ratio=20.0, verify=False)
    assert 1 <= plan.generations <= 3 and len(plan.best_fitness) == plan.generations
    assert plan.entry_radius == RADIUS
    assert plan.total_length == pytest.approx(closed_form_length(PITCH, RADIUS), abs=1e-9)


@pytest.mark.parametrize('ratio', [20.0, 0.05])
def test_a_requested_ratio_outside_one_to_three_is_never_silently_replaced(ratio):
    """
    D10: the requested ratio is evaluated itself, inside the GA's range; not kept: told why.

    At 20 and 0.05 the chain leaps along the path (the independent check: the jump of the
    chain sampled at that ratio), so the GA's answer differs and the note says why.
    """
    scenario = turnaround(pitch=PITCH, head_speed=1.0, turnaround_radius=RADIUS,
                          radius_ratio=ratio)
    jump = chain_jump(scenario, (-10.0, 60.0))[0]
    assert jump > 0.02
    plan = plan_turnaround(population=6, generations=3, radius_ratio=ratio, verify=False)
    assert plan.radius_ratio != ratio and not plan.seed_optimal
    assert plan.ratio_note.startswith('radius_ratios %g were not kept' % ratio), plan.ratio_note
    assert 'leaps' in plan.ratio_note
    assert min(1.0, ratio) <= plan.radius_ratio <= max(3.0, ratio)


@pytest.mark.parametrize('ratio', [1.0, 1.5])
def test_a_feasible_requested_ratio_is_the_answer(ratio):
    plan = plan_turnaround(population=4, generations=2, radius_ratio=ratio)
    assert plan.seed_optimal and plan.radius_ratio == ratio and plan.collision_free
    assert plan.arcs[0].radius == pytest.approx(ratio * plan.arcs[1].radius, rel=1e-12)
    assert plan.total_length == pytest.approx(closed_form_length(PITCH, RADIUS), abs=1e-9)


def test_given_ratio_bounds_must_hold_the_requested_ratio():
    with pytest.raises(ValueError, match=r'radius_ratios \(5.0,\) lie outside ratio_bounds'):
        plan_turnaround(radius_ratio=5.0, ratio_bounds=(1.0, 3.0))


def test_verify_stop_leaves_the_fitness_window_verdict():
    plan = plan_turnaround(verify_stop=lambda: True)
    assert plan.seed_optimal is False and not plan.verified and plan.stopped
    assert plan.checked_window == (-10.0, 60.0) and plan.collision_free


def test_whole_motion_window_reaches_the_tail_exit():
    t0, t1 = whole_motion_window(PITCH, shape(RADIUS, 2.0))
    assert t0 == -100.0
    links = 2.86 + 222 * 1.65
    assert links + s_curve_length(PITCH, RADIUS) < t1 < links + 60.0


@pytest.mark.parametrize('kwargs, match', [
    ({'pitch': 0.0}, 'pitch'),
    ({'turnaround_radius': float('nan')}, 'turnaround_radius'),
    ({'radius_ratio': -2.0}, 'radius_ratio'),
    ({'radius_ratios': (2.0, 0.0)}, 'radius_ratios'),
    ({'sweep_weights': (-1.0, 2.0)}, 'sum to 0'),
    ({'entry_bounds': (2.0, 5.0)}, 'exceeds'),
    ({'entry_bounds': (3.0, 2.0)}, 'low <= high'),
    ({'entry_bounds': (0.0, 2.0)}, 'low <= high'),
    ({'entry_bounds': 'wide'}, 'pair'),
    ({'ratio_bounds': (1.0, float('inf'))}, 'finite'),
    ({'window': (5.0, -5.0)}, 'window'),
    ({'penalty_weight': 0.0}, 'penalty_weight'),
    ({'seed': -1}, 'seed'),
    ({'population': 1}, 'population'),
    ({'generations': 0}, 'generations'),
])
def test_bad_input_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        plan_turnaround(**kwargs)


def test_closed_form_rejects_bad_input():
    for args in ((0.0, 4.5), (1.7, -1.0), (math.nan, 4.5), (1.7, math.inf)):
        with pytest.raises(ValueError):
            s_curve_length(*args)


def _bench_polygons(positions, geometry):
    """Shapely rectangles of the benches from their handles (this file only)."""
    from shapely.geometry import Polygon
    out = []
    for front, rear in zip(positions[:-1], positions[1:]):
        axis = (front - rear) / np.linalg.norm(front - rear)
        normal = np.array([-axis[1], axis[0]]) * geometry.width / 2.0
        a, b = rear - geometry.hole_offset * axis, front + geometry.hole_offset * axis
        out.append(Polygon([a - normal, b - normal, b + normal, a + normal]))
    return out


def test_a_three_arc_turnaround_is_planned_and_checked_by_shapely():
    """
    Three arcs (radii free, the first two sharing the clockwise turn): planned, then checked.

    Independently of the planner and of the project's collision code: the arcs join the two
    spirals and each other tangentially (their own geometry), a shapely polyline of them has
    the plan's length and stays in the 4.5 m circle, every handle of the chain lies on the
    polyline of spiral, arcs and spiral, and no two non-adjacent benches, as shapely
    rectangles, intersect over the fitness window.
    """
    from shapely import STRtree
    from shapely.geometry import Point
    plan = plan_turnaround(radius_ratios=(2.0, 3.0), population=6, generations=3)
    assert len(plan.arcs) == 3 and plan.collision_free and plan.verified
    assert plan.total_length < plan.reference_length - 0.5 and plan.can_shorten
    b = PITCH / (2 * math.pi)
    theta = RADIUS / b
    a = RADIUS * np.array([math.cos(theta), math.sin(theta)])
    heading = -np.array([math.cos(theta) - theta * math.sin(theta),
                         math.sin(theta) + theta * math.cos(theta)])
    heading /= np.linalg.norm(heading)

    def ends(arc):
        out = []
        turn = math.copysign(1.0, arc.sweep_angle)
        for u, angle in ((0.0, arc.start_angle), (arc.length, arc.start_angle + arc.sweep_angle)):
            out.append((arc.point(u), turn * np.array([-math.sin(angle), math.cos(angle)])))
        return out
    joints = [ends(arc) for arc in plan.arcs]
    assert np.allclose(joints[0][0][0], a, atol=1e-9) and np.allclose(joints[0][0][1], heading)
    assert np.allclose(joints[-1][1][0], -a, atol=1e-9)
    assert np.allclose(joints[-1][1][1], heading, atol=1e-9)
    for (_, (p_end, t_end)), ((p_start, t_start), _) in zip(joints[:-1], joints[1:]):
        assert np.allclose(p_end, p_start, atol=1e-9) and np.allclose(t_end, t_start, atol=1e-9)
    arcs = np.vstack([arc.point(np.linspace(0.0, arc.length, 4001)) for arc in plan.arcs])
    assert LineString(arcs).length == pytest.approx(plan.total_length, abs=1e-5)
    assert np.hypot(*arcs.T).max() <= RADIUS + 1e-9
    # the whole path as a polyline: 200 m of each spiral around the arcs
    th = np.linspace(theta, theta + 60.0, 60001)
    spiral_in = b * th[::-1, None] * np.stack([np.cos(th[::-1]), np.sin(th[::-1])], axis=-1)
    path = LineString(np.vstack([spiral_in, arcs, -spiral_in[::-1]]))
    scenario = turnaround(PITCH, shape=plan.shape)
    geometry = scenario.geometry
    times = np.arange(-10.0, 60.0 + 1e-9, 0.5)
    states = scenario.state(times).positions
    for j in range(0, times.size, 7):        # within the polyline's sagitta, r dtheta^2 / 8
        assert max(path.distance(Point(p)) for p in states[:, j]) < 3e-6
    chords = np.linalg.norm(np.diff(states, axis=0), axis=-1)
    assert np.allclose(chords, geometry.link_lengths()[:, None], rtol=0, atol=1e-9)
    for j in range(times.size):
        polys = _bench_polygons(states[:, j], geometry)
        first, second = STRtree(polys).query(polys, predicate='intersects')
        assert not np.any(second >= first + 2), times[j]
