"""dragon_bringup's code style: ament_flake8 over the package, the workspace's one check."""

import pytest
from style_checks import assert_flake8_clean, package_of


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    assert_flake8_clean(package_of(__file__))
