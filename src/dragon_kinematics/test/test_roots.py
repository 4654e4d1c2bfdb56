"""The bracketed root finder on functions whose roots are known in closed form."""

import math

from dragon_kinematics.roots import bounded_minimum, bracketed_root
import pytest


@pytest.mark.parametrize('f, lo, hi, root', [
    (lambda x: x * x - 2.0, 0.0, 2.0, math.sqrt(2.0)),
    (lambda x: math.cos(x) - x, 0.0, 1.0, 0.7390851332151607),   # the Dottie number
    (lambda x: (x - 0.3) ** 3, 0.0, 1.0, 0.3),                   # flat triple root
    (lambda x: math.copysign(abs(x - 412.4738) ** 0.5, x - 412.4738), 400.0, 420.0, 412.4738),
    (lambda x: 1.0 - math.exp(-(x - 5.0)), 0.0, 50.0, 5.0),
])
def test_root_within_tolerance(f, lo, hi, root):
    x = bracketed_root(f, lo, hi, xtol=1e-10)
    assert abs(x - root) <= 1e-10 + 1e-15 * abs(root)


def test_zero_at_an_end_and_bad_brackets():
    assert bracketed_root(lambda x: x - 1.0, 1.0, 2.0, 1e-9) == 1.0
    with pytest.raises(ValueError, match='bracket'):
        bracketed_root(lambda x: x * x + 1.0, -1.0, 1.0, 1e-9)
    with pytest.raises(ValueError, match='empty'):
        bracketed_root(lambda x: x, 1.0, -1.0, 1e-9)


@pytest.mark.parametrize('f, lo, hi, xmin', [
    (lambda x: (x - 0.3) ** 2, 0.0, 1.0, 0.3),
    (lambda x: -math.sin(x), 0.0, 3.0, math.pi / 2),
    (lambda x: abs(x - 0.123456789), 0.0, 1.0, 0.123456789),    # a kink: golden steps only
    (lambda x: x ** 4 - 3.0 * x, 0.0, 2.0, (3.0 / 4.0) ** (1.0 / 3.0)),
])
def test_bounded_minimum_against_closed_forms(f, lo, hi, xmin):
    x, fx = bounded_minimum(f, lo, hi, xatol=1e-11)
    assert abs(x - xmin) <= 1e-7
    assert fx == f(x) and fx <= f(xmin) + 1e-8   # x to xatol + sqrt(eps) |x|


def test_bounded_minimum_of_a_monotone_function_is_at_the_end():
    x, _ = bounded_minimum(lambda x: x, 2.0, 3.0, xatol=1e-9)
    assert 2.0 < x < 2.0 + 1e-7   # within xatol + sqrt(eps) |x| of the end
