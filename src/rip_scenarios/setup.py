from setuptools import find_packages, setup

PACKAGE = 'rip_scenarios'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    description=(
        'The headless closed-loop scenarios that reproduce the paper: set-ups, floors, how '
        'they are run and judged, and the sweep\'s per-condition runs.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)
