from setuptools import find_packages, setup

PACKAGE = 'rip_analysis'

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
        'Metrics and paper-style figures from closed-loop time series, shared by '
        'scenarios and bag analysis; sweep statistics; the analysis of recorded runs.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)
