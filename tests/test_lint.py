"""Style of the Python outside the packages (tests, benchmarks, scripts): the packages' rules."""

import os

from ament_flake8.main import main_with_errors
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PATHS = [os.path.join(ROOT, p) for p in ('tests', 'benchmarks', 'scripts', 'conftest.py')]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8_outside_the_packages():
    rc, errors = main_with_errors(argv=[p for p in PATHS if os.path.exists(p)])
    assert rc == 0, 'Found %d code style errors / warnings:\n%s' % (len(errors),
                                                                    '\n'.join(errors))
