from setuptools import find_packages, setup

package_name = 'dragon_client'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Bench Dragon team',
    maintainer_email='dragon@bench-dragon.dev',
    description='Bench Dragon client library for other robot stacks (no executables).',
    license='Apache-2.0',
    tests_require=['pytest'],
)
