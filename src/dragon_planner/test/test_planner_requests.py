"""Planner requests: fields left at 0 take the contest's values; bad fields are named."""

import math
from types import SimpleNamespace

from dragon_planner.planner_requests import coil_in_limit_args, max_head_speed_args
from dragon_planner.planner_requests import search_pitch_args, turnaround_args
import pytest


def _search(**fields):
    base = {'pitch_min': 0.0, 'pitch_max': 0.0, 'tolerance': 0.0, 'turnaround_radius': 0.0,
            'method': ''}
    return SimpleNamespace(**{**base, **fields})


def _turnaround(**fields):
    base = {'pitch': 0.0, 'turnaround_radius': 0.0, 'radius_ratio': 0.0, 'population': 0,
            'generations': 0, 'seed': 0}
    return SimpleNamespace(**{**base, **fields})


def _head_speed(**fields):
    base = {'pitch': 0.0, 'turnaround_radius': 0.0, 'speed_limit': 0.0, 't_start': 0.0,
            't_end': 0.0}
    return SimpleNamespace(**{**base, **fields})


def test_defaults_are_the_problem_statement():
    # Problem 3: pitch bracket up to 0.55 m, circle of diameter 9 m; problem 4: pitch 1.7 m,
    # R1 = 2 R2, t in [-100, 100] s; problem 5: 2 m/s.
    assert search_pitch_args(_search()) == {
        'pitch_min': 0.30, 'pitch_max': 0.55, 'tolerance': 1e-6, 'turnaround_radius': 4.5,
        'method': 'illinois'}
    assert turnaround_args(_turnaround(), 12, 7) == {
        'pitch': 1.7, 'turnaround_radius': 4.5, 'radius_ratio': 2.0, 'population': 12,
        'generations': 7, 'seed': 0}
    assert coil_in_limit_args(SimpleNamespace(pitch=0.0, head_speed=0.0)) == {
        'pitch': 0.55, 'head_speed': 1.0}
    assert max_head_speed_args(_head_speed()) == {
        'pitch': 1.7, 'turnaround_radius': 4.5, 'speed_limit': 2.0, 't_start': -100.0,
        't_end': 100.0}


def test_given_fields_are_kept():
    args = search_pitch_args(_search(pitch_min=0.4, pitch_max=0.5, tolerance=1e-4,
                                     turnaround_radius=4.0, method='golden'))
    assert args == {'pitch_min': 0.4, 'pitch_max': 0.5, 'tolerance': 1e-4,
                    'turnaround_radius': 4.0, 'method': 'golden'}
    args = max_head_speed_args(_head_speed(t_start=-5.0, t_end=5.0, speed_limit=3.0))
    assert (args['t_start'], args['t_end'], args['speed_limit']) == (-5.0, 5.0, 3.0)


@pytest.mark.parametrize('make,check,word', [
    (lambda: _search(pitch_min=0.5, pitch_max=0.4), search_pitch_args, 'pitch_min < pitch_max'),
    (lambda: _search(tolerance=-1.0), search_pitch_args, 'tolerance must be >= 0'),
    (lambda: _search(tolerance=0.5), search_pitch_args, 'tolerance must be in'),
    (lambda: _search(pitch_min=math.nan), search_pitch_args, 'pitch_min must be finite'),
    (lambda: _search(method='annealing'), search_pitch_args, 'method must be one of'),
    (lambda: _search(turnaround_radius=1000.0), search_pitch_args, 'turnaround_radius must'),
    (lambda: _head_speed(t_start=50.0, t_end=-50.0), max_head_speed_args, 't_start < t_end'),
    (lambda: _head_speed(t_start=-1500.0, t_end=1500.0), max_head_speed_args, 'at most'),
    (lambda: _head_speed(speed_limit=math.inf), max_head_speed_args, 'speed_limit must be'),
    (lambda: SimpleNamespace(pitch=0.0, head_speed=-2.0), coil_in_limit_args, 'head_speed'),
    (lambda: SimpleNamespace(pitch=20.0, head_speed=0.0), coil_in_limit_args, 'pitch must be'),
])
def test_bad_fields_are_refused_by_name(make, check, word):
    with pytest.raises(ValueError, match=word):
        check(make())


@pytest.mark.parametrize('fields,word', [
    ({'population': 1}, 'population must be in'),
    ({'population': 5000}, 'population must be in'),
    ({'generations': 10 ** 6}, 'generations must be at most'),
    ({'radius_ratio': 50.0}, 'radius_ratio must be in'),
    ({'pitch': -1.0}, 'pitch must be >= 0'),
])
def test_bad_turnaround_fields_are_refused_by_name(fields, word):
    with pytest.raises(ValueError, match=word):
        turnaround_args(_turnaround(**fields), 12, 12)
