from setuptools import find_packages, setup

PACKAGE = 'rip_controller'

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
        'Reference generators, swing-up, the adaptive neural tracking controller and '
        'the mode supervisor, with their ROS nodes.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller = rip_controller.controller_node:main',
            'reference = rip_controller.reference_node:main'
        ],
    },
)
