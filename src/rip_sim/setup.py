from setuptools import find_packages, setup

PACKAGE = 'rip_sim'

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
        'Furuta pendulum plant model (Lagrangian dynamics, RK4, sensor model) and the '
        'simulated plant node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plant = rip_sim.plant_node:main'
        ],
    },
)
