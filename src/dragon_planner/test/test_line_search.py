"""Threshold line searches on closed-form step predicates with a known threshold."""

import math

from dragon_planner.line_search import (bisection, golden_section, improved_golden_section,
                                        METHODS, MonotoneCache, RESPHI, threshold_search)
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

SEARCHES = (improved_golden_section, golden_section, bisection)


def step(threshold):
    """Return the predicate x >= threshold (the exact answer every search must find)."""
    return lambda x: x >= threshold


def test_resphi_is_two_minus_golden_ratio():
    phi = (1.0 + math.sqrt(5.0)) / 2.0
    assert RESPHI == pytest.approx(2.0 - phi, abs=1e-15)
    assert RESPHI == pytest.approx(1.0 / phi ** 2, abs=1e-15)


@settings(max_examples=60, deadline=None)
@given(lower=st.floats(-10.0, 10.0), width=st.floats(1e-3, 20.0),
       fraction=st.floats(0.0, 1.0), tolerance=st.floats(1e-9, 1e-2))
def test_every_method_brackets_a_step_threshold(lower, width, fraction, tolerance):
    upper = lower + width
    threshold = lower + fraction * width
    for search in SEARCHES:
        result = search(step(threshold), lower, upper, tolerance)
        assert result.upper - result.lower <= tolerance
        assert abs(result.answer - threshold) <= tolerance / 2 + 1e-12 * (1 + abs(threshold))
        assert result.answer == pytest.approx(0.5 * (result.lower + result.upper), abs=0.0)
        # The bracket never loses the threshold and only ever shrinks.
        assert len(result.lower_history) == result.iterations + 1
        assert len(result.upper_history) == result.iterations + 1
        for a, b in zip(result.lower_history, result.upper_history):
            assert a <= threshold <= b or math.isclose(a, threshold, abs_tol=1e-12)
        assert all(x <= y for x, y in zip(result.lower_history, result.lower_history[1:]))
        assert all(x >= y for x, y in zip(result.upper_history, result.upper_history[1:]))


def test_golden_keeps_its_points_ordered_at_tight_tolerance():
    """Threshold at the upper end with tolerance 1e-9: the reused points must not drift."""
    result = golden_section(step(1.0), 0.0, 1.0, 1e-9)
    assert result.lower <= 1.0 <= result.upper
    assert result.upper - result.lower <= 1e-9


def _iterations_for(ratio, width, tolerance):
    return math.ceil(math.log(width / tolerance) / math.log(1.0 / ratio))


@pytest.mark.parametrize('threshold', [0.3000001, 0.4, 0.5499999])
def test_bisection_and_golden_counts_match_theory(threshold):
    lower, upper, tol = 0.3, 0.55, 1e-6
    bis = bisection(step(threshold), lower, upper, tol)
    # Bisection: width / 2^n <= tol, one call per iteration.
    n = _iterations_for(0.5, upper - lower, tol)
    assert bis.iterations == n and bis.evaluations == n
    gold = golden_section(step(threshold), lower, upper, tol)
    # Plain golden section: width * 0.618^n <= tol, two starting calls then one per iteration.
    n = _iterations_for(1.0 / ((1.0 + math.sqrt(5.0)) / 2.0), upper - lower, tol)
    assert abs(gold.iterations - n) <= 1
    assert gold.evaluations == gold.iterations + 2


def test_improved_golden_best_and_worst_cases():
    lower, upper, tol = 0.0, 1.0, 1e-6
    # Threshold at the lower end: c is always feasible, one call shrinks the width to 0.382.
    best = improved_golden_section(step(lower), lower, upper, tol)
    n = _iterations_for(RESPHI, 1.0, tol)
    assert best.iterations == n and best.evaluations == n
    # Threshold at the upper end: c and d both infeasible, two calls for the same 0.382.
    worst = improved_golden_section(step(upper), lower, upper, tol)
    assert worst.iterations == n and worst.evaluations == 2 * n


def test_improved_golden_middle_branch_keeps_c_d():
    # Threshold between c and d of the first iteration: the bracket becomes exactly [c, d].
    c = RESPHI
    d = 1.0 - RESPHI
    result = improved_golden_section(step(0.5), 0.0, 1.0, 1e-3)
    assert result.lower_history[1] == pytest.approx(c, abs=1e-15)
    assert result.upper_history[1] == pytest.approx(d, abs=1e-15)
    assert result.evaluations >= 2


def test_dispatch_and_check_bracket():
    for method in METHODS:
        result = threshold_search(step(0.42), 0.3, 0.55, 1e-6, method=method, check_bracket=True)
        assert result.method == method
        assert abs(result.answer - 0.42) <= 5e-7
    with pytest.raises(ValueError, match='already feasible'):
        threshold_search(step(0.1), 0.3, 0.55, 1e-6, check_bracket=True)
    with pytest.raises(ValueError, match='infeasible'):
        threshold_search(step(0.9), 0.3, 0.55, 1e-6, check_bracket=True)


@pytest.mark.parametrize('args, match', [
    ((0.55, 0.3, 1e-6), 'inverted'),
    ((0.3, 0.3, 1e-6), 'inverted'),
    ((0.3, 0.55, 0.0), 'tolerance'),
    ((0.3, 0.55, -1e-6), 'tolerance'),
    ((float('nan'), 0.55, 1e-6), 'finite'),
    ((0.3, float('inf'), 1e-6), 'finite'),
    ((0.3, 0.55, float('nan')), 'finite'),
    (('0.3', 0.55, 1e-6), 'lower must be a number'),
])
def test_bad_input_raises(args, match):
    for search in SEARCHES:
        with pytest.raises(ValueError, match=match):
            search(step(0.4), *args)


def test_unknown_method_and_non_callable():
    with pytest.raises(ValueError, match='unknown method'):
        threshold_search(step(0.4), 0.3, 0.55, 1e-6, method='newton')
    with pytest.raises(ValueError, match='callable'):
        bisection(0.4, 0.3, 0.55, 1e-6)


def test_monotone_cache_answers_like_the_predicate():
    rng = np.random.default_rng(7)
    raw = []

    def feasible(x):
        raw.append(x)
        return x >= 0.3
    cache = MonotoneCache(feasible)
    xs = rng.uniform(0.0, 1.0, 200)
    assert [cache(x) for x in xs] == [x >= 0.3 for x in xs]
    assert cache.real == len(raw) < 40
    assert cache.infeasible < 0.3 <= cache.feasible
