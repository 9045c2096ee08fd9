"""Build description of paip_control (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'paip_control'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/ament_index/resource_index/paip_verbs', ['resource/paip_verbs/' + PACKAGE]),
        ('share/' + PACKAGE + '/scenarios', glob('test/scenarios/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PaiP developers',
    maintainer_email='paip@example.org',
    description='Cartesian impedance control that tracks the plan compliantly under contact-force limits.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'impedance_controller = paip_control.impedance_controller_node:main',
            'bench_control = paip_control.bench_control:main',
        ],
    },
)
