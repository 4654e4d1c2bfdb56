"""
The worked examples that used to be doctests, kept here when the docstrings became contracts.

Each value is known independently of the code: a closed form (a chord of a circle, a 3-4-5
triangle, the S-curve's length r (pi - 2 gamma) / cos gamma), a hand computation (a bench's
handle spacing, a playback clock's seconds) or the exact wording of a refusal. The design notes
that explain them are in docs/kinematics.md.
"""

import math

from dragon_kinematics import spiral
from dragon_kinematics.arguments import positive, real
from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.chain import ChainError, place_chain, speeds_and_links
from dragon_kinematics.dragon import Dragon
from dragon_kinematics.inputs import COIL_IN_PITCH, PITCH_TOLERANCE
from dragon_kinematics.interrupt import StopToken
from dragon_kinematics.pieces import ARC, LINE, piece_rows, piece_spec, SPIRAL, spiral_parts
from dragon_kinematics.playback import Playback, request_scenario, scenario_window
from dragon_kinematics.roots import illinois_update
from dragon_kinematics.route import ArcSpec, LineSpec, Route, SpiralSpec
from dragon_kinematics.scenarios import coil_in, coil_in_route, route_scenario, turnaround
from dragon_kinematics.scenarios import turnaround_route
from dragon_kinematics.turnaround_shape import Arc, default_sweeps, turnaround_curve
from dragon_kinematics.turnaround_shape import TurnaroundShape
import numpy as np
import pytest


def test_refusals_name_the_argument_and_quote_it():
    assert positive('pitch', 0.55) == 0.55
    with pytest.raises(ValueError, match=r'^pitch must be finite and positive, got 0\.0$'):
        positive('pitch', 0)
    with pytest.raises(ValueError, match=r'^tolerance must be finite and positive, got inf$'):
        positive('tolerance', float('inf'))
    with pytest.raises(ValueError, match=r'^t_start must be finite, got nan$'):
        real('t_start', float('nan'))
    with pytest.raises(ValueError, match=r"^t_end must be a number, got '3'$"):
        real('t_end', '3')


def test_no_head_beyond_the_coil_in_centre():
    # the coil-in route ends at the spiral centre, s = 0: no head 10 m beyond it
    with pytest.raises(ChainError, match=r'^head s = 10 m is beyond the end of the path '
                                         r'\(s_max = 0 m\)$'):
        place_chain(coil_in_route(0.55), 10.0, [1.0])


def test_a_chord_of_a_circle_spans_its_arc_and_moves_at_the_head_speed():
    # a 3 m chord of a 5 m circle spans the arc 2 R asin(d / 2R) = 10 asin 0.3, so with the head
    # at the end of a half circle, (-5, 0), handle 1 is at (-5 cos 2a, 5 sin 2a), sin a = 0.3
    half_circle = Route.from_pieces([ArcSpec((0.0, 0.0), 5.0, 0.0, math.pi)])
    placed = place_chain(half_circle, 5.0 * math.pi, [3.0])
    assert placed.s.shape == (2, 1)
    assert abs(placed.s[0, 0] - placed.s[1, 0] - 10.0 * math.asin(0.3)) < 1e-12
    assert np.allclose(placed.positions[1, 0], [-4.1, 3.0 * math.sqrt(0.91)], rtol=0, atol=1e-9)
    assert np.allclose(placed.tangents[0, 0], [0.0, -1.0], rtol=0, atol=1e-12)  # ccw at (-5, 0)
    # a chord makes equal angles with the tangents at its ends: every handle at the head speed
    arc = Route.from_pieces([ArcSpec((0.0, 0.0), 4.0, 0.0, math.pi)])
    placed = place_chain(arc, [10.0, 12.0], [2.0, 3.0])
    speeds = speeds_and_links(placed.positions, placed.tangents, 1.5)[0]
    assert np.allclose(speeds, 1.5, rtol=0, atol=1e-12)


def test_the_contest_dragon_and_a_refused_one():
    assert Dragon().is_contest()
    with pytest.raises(ValueError, match=r'^n_benches must be in \[3, 10000\], got 2$'):
        Dragon.from_values({'n_benches': 2})
    assert BenchGeometry().n_benches == 223
    with pytest.raises(ValueError, match=r'^hole_offset 1\.2 leaves no handle spacing on a '
                                         r'bench of body_length 2\.2 '):
        BenchGeometry(hole_offset=1.2).validate()


def test_a_quantity_refuses_outside_its_range_and_a_request_zero_is_the_default():
    assert PITCH_TOLERANCE.check(1e-6) == 1e-6
    with pytest.raises(ValueError, match=r'^coil_in_pitch must be in \[0\.05, 10\] m, '
                                         r'got 5e-324$'):
        COIL_IN_PITCH.check(5e-324)
    assert COIL_IN_PITCH.or_default(0.0, label='pitch') == 0.55
    with pytest.raises(ValueError, match=r'^pitch must be 0 \(= 0\.55 m\) or in \[0\.05, 10\] m, '
                                         r'got -1\.0$'):
        COIL_IN_PITCH.or_default(-1.0, label='pitch')


def test_a_stop_token_turns_true_once_requested():
    token = StopToken()
    assert not token()
    token.request('timed out')
    token.request('later')                  # the first reason is kept
    assert token() and token.reason == 'timed out'


def test_piece_rows_of_hand_checked_pieces():
    # half a circle of radius 2 m, clockwise: 2 pi m long, turning at -1 / 2 rad per m
    rows = piece_rows([ArcSpec((0.0, 0.0), 2.0, 0.0, -math.pi)])
    assert rows['length'][0] == 2.0 * math.pi and rows['omega'].tolist() == [-0.5]
    # inward from ring 2 of a 1 m spiral (theta = 4 pi, r = 2 m) to ring 1: on +x, p falling
    rows = piece_rows([SpiralSpec((0.0, 0.0), 1.0, 4.0 * math.pi, 2.0 * math.pi)])
    assert np.allclose(rows['start_point'][0], [2.0, 0.0], rtol=0, atol=1e-12)
    assert rows['sign'].tolist() == [-1.0]
    rows = piece_rows([LineSpec((0, 0), (2, 0)), ArcSpec((2, 1), 1.0, -math.pi / 2, 1.0)])
    assert rows['kind'].tolist() == [LINE, ARC] and rows['length'].tolist() == [2.0, 1.0]


def test_piece_spec_reads_a_dict_and_refuses_a_line_without_length():
    spec = piece_spec({'kind': 1, 'center': (0, 0), 'radius': 2.0, 'start_angle': 0.0,
                       'sweep_angle': 3.0})
    assert spec == ArcSpec(center=(0.0, 0.0), radius=2.0, start_angle=0.0, sweep_angle=3.0)
    with pytest.raises(ValueError, match=r'^a LINE needs distinct start and end$'):
        piece_spec({'kind': 0, 'start': (0, 0), 'end': (0, 0)})


def test_spiral_parts_picks_the_spiral_rows():
    kinds = np.array([LINE, SPIRAL, ARC, SPIRAL], dtype=np.int8)
    parts = spiral_parts(kinds, np.array([1, 3]), np.array([1, 2]))
    assert [(where.tolist(), k) for where, k in parts] == [([True, False], 1),
                                                           ([False, False], 3)]


def test_routes_of_hand_checked_shapes():
    # a right angle: 3 m along +x, then 4 m along +y
    route = Route.from_points([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)])
    assert (route.length, route.pieces, route.has_corners) == (7.0, 2, True)
    assert np.allclose(route.tangent(5.0), [0.0, 1.0], rtol=0, atol=1e-12)
    assert abs(float(route.turning(6.0)) - 0.5 * math.pi) < 1e-12
    assert Route.from_points([(0, 0), (0, 0), (1, 0)]).pieces == 1
    with pytest.raises(ValueError, match=r'^point 1 has a NaN or infinite coordinate$'):
        Route.from_points([(0, 0), (float('nan'), 0)])
    # a quarter circle of radius 2 m, then a line back to the centre: pi + 2 m
    route = Route.from_pieces([ArcSpec((0.0, 0.0), 2.0, 0.0, math.pi / 2.0),
                               {'kind': LINE, 'start': (0.0, 2.0), 'end': (0.0, 0.0)}])
    assert abs(route.length - (math.pi + 2.0)) < 1e-12
    assert route.kinds.tolist() == [ARC, LINE] and route.end.tolist() == [0.0, 0.0]
    # a coil-in spiral of pitch 1 m from infinity: s = 0 at the centre, ring 1 one turn back
    coil = Route.from_specs([SpiralSpec((0.0, 0.0), 1.0, math.inf, 0.0)])
    ring = float(spiral.arc_length(2.0 * math.pi, 1.0 / (2.0 * math.pi)))
    assert (coil.s_min, coil.s_max) == (-math.inf, 0.0)
    assert np.allclose(coil.position(-ring), [1.0, 0.0], rtol=0, atol=1e-12)


def test_the_contest_scenarios_at_hand_checked_places():
    state = coil_in().state([0.0, 100.0])
    assert state.positions.shape == (224, 2, 2) and state.bench_yaw.shape == (223, 2)
    assert state.speeds[0].tolist() == [1.0, 1.0] and (state.segments == 0).all()
    scenario = coil_in(head_speed=2.0)
    assert (scenario.head_s([0.0, 10.0]) - scenario.s_head0).tolist() == [0.0, 20.0]
    # ring 16 of the 0.55 m spiral is at r = 8.8 m on +x
    ring_16 = float(spiral.arc_length(32.0 * math.pi, 0.55 / (2.0 * math.pi)))
    assert np.allclose(coil_in_route(0.55).position(-ring_16), [8.8, 0.0], rtol=0, atol=1e-9)
    route = turnaround_route(1.7, turnaround_curve(1.7))
    assert route.kinds.tolist() == [SPIRAL, ARC, ARC, SPIRAL]
    assert np.allclose(route.position(0.0), route.start)
    state = turnaround().state(0.0)          # t = 0: the head enters the first arc, r = 4.5 m
    assert abs(float(np.hypot(*state.positions[0, 0])) - 4.5) < 1e-12
    assert int(state.segments[0, 0]) == 1
    # along a 500 m line the chain lies straight behind the start: 2.86 + 222 x 1.65 = 369.16 m
    scenario = route_scenario(Route.from_points([(0.0, 0.0), (500.0, 0.0)]))
    assert scenario.t_default == (0.0, 500.0)
    assert abs(float(scenario.state(0.0).positions[-1, 0, 0]) + 369.16) < 1e-9


def test_an_arc_and_the_turnaround_shapes():
    # a quarter circle of radius 2 m, ccw from (2, 0): half way along, (sqrt 2, sqrt 2)
    arc = Arc(center=np.zeros(2), radius=2.0, start_angle=0.0, sweep_angle=math.pi / 2.0,
              length=math.pi)
    assert np.allclose(arc.point([0.0, math.pi / 2.0, math.pi]),
                       [[2.0, 0.0], [math.sqrt(2.0), math.sqrt(2.0)], [0.0, 2.0]],
                       rtol=0, atol=1e-12)
    assert default_sweeps(2) == (-1.0, 1.0) and default_sweeps(3) == (-0.5, -0.5, 1.0)
    shape = TurnaroundShape(4.5)                 # the contest's: R1 = 2 R2
    assert (shape.n_arcs, shape.radii, shape.sweeps) == (2, (2.0, 1.0), (-1.0, 1.0))
    with pytest.raises(ValueError, match=r'^sweep_weights must sum to 0 \(the turn ends heading '
                                         r'as it began\), got sum 1$'):
        TurnaroundShape(4.5, (1.0, 2.0), (-1.0, 1.0, 1.0))
    # two arcs' radii sum to r / cos gamma; the first arc split in two halves is the same curve
    gamma = math.atan(1.7 / (2.0 * math.pi * 4.5))
    two = turnaround_curve(1.7, TurnaroundShape(4.5, (2.0,)))
    assert abs(sum(a.radius for a in two.arcs) - 4.5 / math.cos(gamma)) < 1e-9
    three = turnaround_curve(1.7, TurnaroundShape(4.5, (2.0, 2.0)))
    assert len(three.arcs) == 3 and abs(three.total_length - two.total_length) < 1e-9


def test_the_illinois_rule_halves_an_end_kept_twice():
    # c replaces b (same sign); a stays a second time, so its value -1 is halved
    assert illinois_update(0.0, -1.0, 2.0, 2.0, 1.0, 0.5, -1) == (0.0, -0.5, 1.0, 0.5, -1)
    # c replaces a; b stays for the first time: nothing halved
    assert illinois_update(0.0, -1.0, 1.0, 0.5, 0.5, -0.25, -1) == (0.5, -0.25, 1.0, 0.5, 1)


def test_the_spiral_arc_length_inverts():
    s = spiral.arc_length(np.array([0.5, 40.0]), 0.2)
    theta = spiral.unchecked_theta_from_arc_length(s, 0.2)
    assert np.allclose(theta, [0.5, 40.0], rtol=1e-14, atol=0)


def test_the_playback_clock_pauses_resumes_ends_and_restarts():
    assert scenario_window('turnaround', 0.0, 0.0) == (-100.0, 100.0)
    with pytest.raises(ValueError, match=r'^pitch must be 0 \(= 0\.55 m\) or in \[0\.05, 10\] m, '
                                         r'got 5e-324$'):
        request_scenario('coil_in', 5e-324, 0.0, Dragon())
    p = Playback((0.0, 10.0), scale=2.0, loop=False, now_s=0.0)
    assert p.at(3.0) == (6.0, False, 6.0)           # 2 scenario s per s
    p.set_scale(0.0, now_s=3.0)
    assert p.at(100.0) == (6.0, False, 6.0)         # paused
    p.set_scale(1.0, now_s=100.0)
    assert p.at(103.0) == (9.0, False, 9.0)         # resumed where it stood
    assert p.at(200.0) == (10.0, True, 10.0)        # past the end: both stop
    p.restart((0.0, 10.0), now_s=200.0)
    assert p.at(201.0) == (1.0, False, 11.0)        # played seconds go on counting
