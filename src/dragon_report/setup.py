from setuptools import find_packages, setup

package_name = 'dragon_report'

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
    description='Bench Dragon report: answers, contest files, figures, animations, summary.',
    license='Apache-2.0',
    tests_require=['pytest'],
    # A plain script, not a console_scripts entry point (scripts/dragon_answer says why).
    scripts=['scripts/dragon_answer'],
)
