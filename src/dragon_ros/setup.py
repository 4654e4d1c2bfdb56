"""Set up dragon_ros with the workspace's one setup() (scripts/ament_package_setup.py)."""

import os
import sys

# realpath: colcon --symlink-install runs a link to this file from its build folder.
package_dir = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(package_dir, '..', '..', 'scripts'))
from ament_package_setup import ament_package_setup  # noqa: E402 (found through sys.path above)

# A library: no executables.
ament_package_setup(__file__)
