from setuptools import find_packages, setup

PACKAGE = 'rip_ident'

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
    description='Identification of P1..P7 from recorded experiments and the experiment node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ident_experiment = rip_ident.experiment_node:main'
        ],
    },
)
