from setuptools import find_packages, setup

PACKAGE = 'rip_bag'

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
        'MCAP (rosbag2-compatible) recorder, player, inspector, recovery and offline '
        'analysis.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = rip_bag.recorder_node:main'
        ],
    },
)
