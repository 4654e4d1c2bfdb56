"""The Illinois root finder on closed-form margins whose roots are known exactly."""

import math

from dragon_planner.root_search import illinois
from hypothesis import given, settings
from hypothesis import strategies as st
import pytest


def test_square_root_of_two_in_a_few_evaluations():
    result = illinois(lambda x: x * x - 2.0, 0.0, 2.0, 1e-10)
    assert result.lower < math.sqrt(2.0) <= result.upper
    assert result.upper - result.lower <= 1e-10
    assert result.answer == result.upper
    # Bisection would need ceil(log2(2 / 1e-10)) = 35 evaluations.
    assert result.evaluations <= 12
    assert len(result.lower_history) == result.iterations + 1 == len(result.upper_history)


@settings(max_examples=80, deadline=None)
@given(root=st.floats(0.01, 0.99), power=st.sampled_from([1.0, 3.0, 0.5]),
       tolerance=st.floats(1e-9, 1e-3))
def test_brackets_the_root_of_monotone_margins(root, power, tolerance):
    """Odd powers and a square-root kink: the final bracket holds the exact root."""
    def margin(x):
        d = x - root
        return math.copysign(abs(d) ** power, d)
    result = illinois(margin, 0.0, 1.0, tolerance)
    assert margin(result.lower) <= 0.0 < margin(result.upper)
    assert result.upper - result.lower <= tolerance
    assert result.lower <= root <= result.upper
    # At worst one bisection every third step (a flat triple root): 3x bisection's count.
    assert result.evaluations <= 3 * math.ceil(math.log2(1.0 / tolerance)) + 6


def test_confirm_overrules_a_feasible_end():
    """A margin that is slightly optimistic: the confirmation finds the true side."""
    true_root = 0.5

    def optimistic(x):
        return x - (true_root - 1e-4)    # says feasible 1e-4 too early

    confirmed = []

    def confirm(x):
        confirmed.append(x)
        return None if x >= true_root else -1e-6
    result = illinois(optimistic, 0.0, 1.0, 1e-6, confirm=confirm)
    assert result.lower < true_root <= result.upper
    assert result.upper - result.lower <= 1e-6
    assert len(confirmed) >= 2 and result.evaluations >= 2 + len(confirmed)


@pytest.mark.parametrize('lower, upper, match', [
    (0.6, 1.0, 'already feasible'), (0.0, 0.4, 'infeasible'), (1.0, 0.0, 'inverted'),
    (0.0, math.nan, 'upper')])
def test_bad_brackets_are_refused(lower, upper, match):
    with pytest.raises(ValueError, match=match):
        illinois(lambda x: x - 0.5, lower, upper, 1e-6)


def test_non_finite_margin_is_refused():
    with pytest.raises(ValueError, match='not finite'):
        illinois(lambda x: math.nan, 0.0, 1.0, 1e-6)
