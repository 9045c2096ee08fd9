"""Build description of paip_sim_bridge (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'paip_sim_bridge'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/scenarios', glob('scenarios/*.yaml') + glob('scenarios/*.json')),
        ('share/ament_index/resource_index/paip_verbs', ['resource/paip_verbs/' + PACKAGE]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PaiP developers',
    maintainer_email='paip@example.org',
    description='PyBullet cabinet world, e-skin emulation and scenario generator: the simulated arm and world PaiP reaches into.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_bridge = paip_sim_bridge.sim_bridge_node:main',
            'bench_bridge = paip_sim_bridge.bench_bridge:main',
            'make_scenario = paip_sim_bridge.make_scenario:main',
        ],
    },
)
