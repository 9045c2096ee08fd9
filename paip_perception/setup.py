"""Build description of paip_perception (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'paip_perception'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/ament_index/resource_index/paip_verbs', ['resource/paip_verbs/' + PACKAGE]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PaiP developers',
    maintainer_email='paip@example.org',
    description='Interaction-feature estimation from touch (recursive least squares theta), the memory pool and the observed grid.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'tactile_estimator = paip_perception.tactile_estimator_node:main',
            'bench_perception = paip_perception.bench_perception:main',
        ],
    },
)
