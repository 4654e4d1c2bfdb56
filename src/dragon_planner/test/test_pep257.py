"""dragon_planner's docstrings: ament_pep257 over the package, the workspace's one check."""

import pytest
from style_checks import assert_pep257_clean, package_of


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    assert_pep257_clean(package_of(__file__))
