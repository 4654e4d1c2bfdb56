from glob import glob

from setuptools import find_packages, setup

package_name = 'dragon_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Bench Dragon team',
    maintainer_email='dragon@bench-dragon.dev',
    description='Bench Dragon start script, its supervision and the main job.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'dragon_bringup = dragon_bringup.bringup:main',
            'dragon_main_job = dragon_bringup.main_job:main',
        ],
    },
)
