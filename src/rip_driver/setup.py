from setuptools import find_packages, setup

PACKAGE = 'rip_driver'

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
        'NI-DAQmx driver for the rig (two quadrature encoders in, motor voltage out), a '
        'simulated DAQ backend, and the safety layer.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'daq_driver = rip_driver.driver_node:main'
        ],
    },
)
