"""
The workspace's style checks, one of each: ament_flake8 and ament_pep257 over given paths.

Every package's test/test_flake8.py and test/test_pep257.py call these on their package's
folder, and test_lint.py on the Python outside the packages: the same rules everywhere. This
folder is on pytest's path (pytest.ini), from the workspace root as from a package's folder
(colcon test runs pytest there; pytest still finds the workspace's pytest.ini).
"""

import os

from ament_flake8.main import main_with_errors as flake8_main
from ament_pep257.main import main as pep257_main


def package_of(test_file):
    """Return the package folder of one of its test files (``__file__`` of test/test_*.py)."""
    return os.path.dirname(os.path.dirname(os.path.abspath(test_file)))


def assert_flake8_clean(*paths):
    """Fail with every ament_flake8 error or warning in ``paths`` (files or folders)."""
    rc, errors = flake8_main(argv=[str(path) for path in paths])
    assert rc == 0, 'Found %d code style errors / warnings:\n%s' % (len(errors),
                                                                    '\n'.join(errors))


def assert_pep257_clean(*paths):
    """Fail when ament_pep257 finds a docstring against its conventions in ``paths``."""
    assert pep257_main(argv=[str(path) for path in paths]) == 0, \
        'Found docstring style errors / warnings (printed above)'
