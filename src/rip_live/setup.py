from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'rip_live'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/layouts', glob('layouts/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    description='Foxglove live view of the RIP stack: 3D scene, plots, mode and live tuning.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'live = rip_live.live_node:main'
        ],
    },
)
