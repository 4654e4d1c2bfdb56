"""
The one setup() of the workspace's ament_python packages: each package's setup.py calls it.

A package's setup.py says only what is its own: its executables (one ``console_scripts`` entry
each; setup.cfg's ``script_dir`` puts them in lib/<package>, where ``ros2 run`` looks), plain
scripts, and the folders it installs into share/<package>. What every package has alike comes
from here: name, version, description, maintainer and license from its package.xml (format 3:
the one place they are written), its Python packages (not test/), the ament index marker
resource/<package> and package.xml installed into share, and pytest as the test dependency
colcon looks for before it runs ``colcon test``.

setup.py runs in the package's folder (colcon and pip run it there), so the paths here are
relative to it. Standard library and setuptools only: it runs before anything is installed.
"""

import glob
import os
from xml.etree import ElementTree

from setuptools import find_packages, setup


def package_metadata(package_dir):
    """Return setup()'s name, version, description, maintainer(_email), license: package.xml's."""
    path = os.path.join(package_dir, 'package.xml')
    root = ElementTree.parse(path).getroot()
    if root.tag != 'package' or root.get('format') != '3':
        raise ValueError('%s: expected <package format="3">' % path)
    maintainer = root.find('maintainer')
    fields = {'name': root.findtext('name'), 'version': root.findtext('version'),
              'description': root.findtext('description'),
              'maintainer': None if maintainer is None else maintainer.text,
              'maintainer_email': None if maintainer is None else maintainer.get('email'),
              'license': root.findtext('license')}
    missing = sorted(key for key, value in fields.items() if not (value or '').strip())
    if missing:
        raise ValueError('%s: no %s' % (path, ', '.join(missing)))
    # package.xml may wrap its text over lines; setup() wants one line each.
    return {key: ' '.join(value.split()) for key, value in fields.items()}


def ament_package_setup(setup_py, console_scripts=(), scripts=(), share=()):
    """
    Run setup() for the package whose setup.py is ``setup_py`` (pass ``__file__``).

    ``console_scripts``: 'executable = module:function' entries; ``scripts``: plain scripts
    installed as they are (paths in the package); ``share``: (folder, glob pattern) pairs, the
    files matching the pattern installed into share/<package>/<folder>.
    """
    package_dir = os.path.dirname(os.path.realpath(setup_py))
    metadata = package_metadata(package_dir)
    name = metadata['name']
    data_files = [('share/ament_index/resource_index/packages', ['resource/' + name]),
                  ('share/' + name, ['package.xml'])]
    for folder, pattern in share:
        found = sorted(os.path.relpath(path, package_dir)
                       for path in glob.glob(os.path.join(package_dir, pattern))
                       if os.path.isfile(path))
        data_files.append(('share/%s/%s' % (name, folder), found))
    entry_points = {'console_scripts': list(console_scripts)} if console_scripts else {}
    setup(packages=find_packages(where=package_dir, exclude=['test', 'test.*']),
          data_files=data_files, scripts=list(scripts), entry_points=entry_points,
          install_requires=['setuptools'], zip_safe=True, tests_require=['pytest'], **metadata)
