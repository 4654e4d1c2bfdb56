"""Planner requests: fields left at 0 take the graph's dragon's values; bad fields are named."""

import math
from types import SimpleNamespace

from dragon_kinematics.bench import BenchGeometry
from dragon_kinematics.dragon import Dragon
from dragon_kinematics.turnaround_shape import TurnaroundShape
from dragon_planner.planner_requests import coil_in_limit_args, max_head_speed_args
from dragon_planner.planner_requests import search_pitch_args
from dragon_planner.turnaround_requests import turnaround_args
import pytest

CONTEST = Dragon()


def _search(**fields):
    base = {'pitch_min': 0.0, 'pitch_max': 0.0, 'tolerance': 0.0, 'turnaround_radius': 0.0,
            'method': ''}
    return SimpleNamespace(**{**base, **fields})


def _turnaround(**fields):
    base = {'pitch': 0.0, 'turnaround_radius': 0.0, 'radius_ratio': 0.0, 'radius_ratios': [],
            'sweep_weights': [], 'population': 0, 'generations': 0, 'seed': 0}
    return SimpleNamespace(**{**base, **fields})


def _head_speed(**fields):
    base = {'pitch': 0.0, 'turnaround_radius': 0.0, 'speed_limit': 0.0, 't_start': 0.0,
            't_end': 0.0}
    return SimpleNamespace(**{**base, **fields})


def _without_geometry(checked):
    """Return a checked request's fields by name, but the dragon's benches and start angle."""
    return {k: v for k, v in vars(checked).items() if k not in ('geometry', 'theta0')}


def test_defaults_are_the_problem_statement():
    # Problem 3: pitch bracket up to 0.55 m, circle of diameter 9 m; problem 4: pitch 1.7 m,
    # R1 = 2 R2, t in [-100, 100] s; problem 5: 2 m/s.
    assert _without_geometry(search_pitch_args(_search(), CONTEST)) == {
        'pitch_min': 0.30, 'pitch_max': 0.55, 'tolerance': 1e-6, 'turnaround_radius': 4.5,
        'method': 'illinois'}
    request = turnaround_args(_turnaround(), CONTEST, 12, 7)
    assert (request.pitch, request.turnaround_radius, request.radius_ratios,
            request.sweep_weights, request.seed) == (1.7, 4.5, (2.0,), (-1.0, 1.0), 0)
    assert (request.config.population, request.config.generations) == (12, 7)
    assert _without_geometry(coil_in_limit_args(SimpleNamespace(pitch=0.0, head_speed=0.0),
                                                CONTEST)) == {'pitch': 0.55, 'head_speed': 1.0}
    assert _without_geometry(max_head_speed_args(_head_speed(), CONTEST)) == {
        'pitch': 1.7, 'turnaround_radius': 4.5, 'speed_limit': 2.0, 't_start': -100.0,
        't_end': 100.0, 'shape': CONTEST.shape()}


def test_defaults_follow_the_graphs_dragon():
    dragon = Dragon(geometry=BenchGeometry(width=0.36, n_benches=120), coil_in_pitch=0.6,
                    turnaround_pitch=1.8, head_speed=1.5, turnaround_radius=4.0,
                    radius_ratio=1.5, speed_limit=2.5)
    args = coil_in_limit_args(SimpleNamespace(pitch=0.0, head_speed=0.0), dragon)
    assert (args.pitch, args.head_speed, args.geometry) == (0.6, 1.5, dragon.geometry)
    assert args.theta0 == dragon.start_angle == 32 * math.pi
    request = turnaround_args(_turnaround(), dragon, 12, 7)
    assert (request.pitch, request.turnaround_radius, request.radius_ratios) == (1.8, 4.0, (1.5,))
    assert request.geometry.n_benches == 120
    three = turnaround_args(_turnaround(radius_ratios=[2.0, 3.0]), dragon, 12, 7)
    assert three.radius_ratios == (2.0, 3.0) and three.sweep_weights == (-0.5, -0.5, 1.0)
    args = max_head_speed_args(_head_speed(), dragon)
    assert (args.pitch, args.speed_limit, args.shape) == (1.8, 2.5, dragon.shape())
    args = max_head_speed_args(_head_speed(turnaround_radius=4.2), dragon)
    assert args.shape == TurnaroundShape(4.2, (1.5,))
    assert search_pitch_args(_search(), dragon).turnaround_radius == 4.0


def test_empty_ratio_fields_take_the_dragons_shape_whatever_its_arcs(monkeypatch):
    """A request that names no arcs gets ``Dragon.shape()``: no count of two arcs on the way."""
    three = TurnaroundShape(4.5, (2.0, 3.0), (-1.0, -2.0, 3.0))
    monkeypatch.setattr(Dragon, 'shape', lambda self: three)
    request = turnaround_args(_turnaround(), Dragon(), 12, 7)
    assert (request.radius_ratios, request.sweep_weights) == ((2.0, 3.0), (-1.0, -2.0, 3.0))
    given = turnaround_args(_turnaround(sweep_weights=[-1.0, -1.0, 2.0]), Dragon(), 12, 7)
    assert (given.radius_ratios, given.sweep_weights) == ((2.0, 3.0), (-1.0, -1.0, 2.0))
    two = turnaround_args(_turnaround(radius_ratio=1.5), Dragon(), 12, 7)
    assert (two.radius_ratios, two.sweep_weights) == ((1.5,), (-1.0, 1.0))
    assert max_head_speed_args(_head_speed(), Dragon()).shape == three


def test_given_fields_are_kept():
    args = search_pitch_args(_search(pitch_min=0.4, pitch_max=0.5, tolerance=1e-4,
                                     turnaround_radius=4.0, method='golden'), CONTEST)
    assert _without_geometry(args) == {'pitch_min': 0.4, 'pitch_max': 0.5, 'tolerance': 1e-4,
                                       'turnaround_radius': 4.0, 'method': 'golden'}
    args = max_head_speed_args(_head_speed(t_start=-5.0, t_end=5.0, speed_limit=3.0), CONTEST)
    assert (args.t_start, args.t_end, args.speed_limit) == (-5.0, 5.0, 3.0)


@pytest.mark.parametrize('make,check,word', [
    (lambda: _search(pitch_min=0.5, pitch_max=0.4), search_pitch_args, 'pitch_min < pitch_max'),
    (lambda: _search(tolerance=-1.0), search_pitch_args, r'tolerance must be 0 \(= 1e-06 m\)'),
    (lambda: _search(tolerance=0.5), search_pitch_args, 'at most the bracket width'),
    (lambda: _search(pitch_min=math.nan), search_pitch_args, r'pitch_min must be in \[0.05'),
    (lambda: _search(pitch_min=5e-324, pitch_max=0.5), search_pitch_args, 'pitch_min must be'),
    (lambda: _search(method='annealing'), search_pitch_args, 'method must be one of'),
    (lambda: _search(turnaround_radius=1000.0), search_pitch_args, 'turnaround_radius must'),
    (lambda: _head_speed(t_start=50.0, t_end=-50.0), max_head_speed_args, 't_start < t_end'),
    (lambda: _head_speed(t_start=-1500.0, t_end=1500.0), max_head_speed_args,
     r't_end - t_start must be in \[1e-06, 2000\] s'),
    (lambda: _head_speed(speed_limit=math.inf), max_head_speed_args, 'speed_limit must be'),
    (lambda: _head_speed(t_start=math.nan, t_end=1.0), max_head_speed_args, 't_start must be'),
    (lambda: SimpleNamespace(pitch=0.0, head_speed=-2.0), coil_in_limit_args, 'head_speed'),
    (lambda: SimpleNamespace(pitch=20.0, head_speed=0.0), coil_in_limit_args, 'pitch must be'),
    (lambda: SimpleNamespace(pitch=1e-323, head_speed=0.0), coil_in_limit_args,
     r'pitch must be 0 \(= 0.55 m\) or in \[0.05, 10\] m'),
])
def test_bad_fields_are_refused_by_name(make, check, word):
    with pytest.raises(ValueError, match=word):
        check(make(), CONTEST)


@pytest.mark.parametrize('fields,word', [
    ({'population': 1}, r'population must be 0 \(= 12\) or in \[2, 1000\]'),
    ({'population': 5000}, 'population must be'),
    ({'generations': 10 ** 6}, r'generations must be 0 \(= 12\) or in \[1, 100000\]'),
    ({'radius_ratio': 50.0}, r'radius_ratio must be 0 \(= 2\) or in \[0.05, 20\]'),
    ({'radius_ratios': [2.0, 0.0]}, r'radius_ratios\[1\] must be in \[0.05, 20\]'),
    ({'sweep_weights': [1.0, 1.0]}, 'sweep_weights must sum to 0'),
    ({'pitch': -1.0}, r'pitch must be 0 \(= 1.7 m\) or in'),
])
def test_bad_turnaround_fields_are_refused_by_name(fields, word):
    with pytest.raises(ValueError, match=word):
        turnaround_args(_turnaround(**fields), CONTEST, 12, 12)
