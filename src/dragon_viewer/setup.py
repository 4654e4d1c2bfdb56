from glob import glob

from setuptools import find_packages, setup

package_name = 'dragon_viewer'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/web', glob('web/*')),
        ('share/' + package_name + '/layouts', glob('layouts/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Bench Dragon team',
    maintainer_email='dragon@bench-dragon.dev',
    description='Live views of the Bench Dragon graph: Foxglove relay and an offline page.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'viewer_node = dragon_viewer.viewer_node:main',
        ],
    },
)
