from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'rip_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/params', glob('params/*.yaml')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.xml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    description=(
        'The rip command: node sets, parameter tools, headless scenarios and open-loop '
        'simulation.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'rip = rip_bringup.cli:main'
        ],
    },
)
