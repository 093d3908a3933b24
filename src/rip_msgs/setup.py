from setuptools import find_packages, setup

PACKAGE = 'rip_msgs'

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
        'Topic names, joint names, QoS profiles and message conversions: the one '
        'interface contract of the RIP stack.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)
