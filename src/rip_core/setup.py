from setuptools import find_packages, setup

PACKAGE = 'rip_core'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['fastdds_loopback.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    description=(
        'The node runtime, the parameter framework, the DDS transport and scheduling of '
        'the RIP stack.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)
