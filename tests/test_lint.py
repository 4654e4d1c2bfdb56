"""Style of the Python outside the packages (tests, benchmarks, scripts): the packages' rules."""

import os

import pytest
from style_checks import assert_flake8_clean

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PATHS = [os.path.join(ROOT, p) for p in ('tests', 'benchmarks', 'scripts', 'conftest.py')]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8_outside_the_packages():
    assert_flake8_clean(*[p for p in PATHS if os.path.exists(p)])
