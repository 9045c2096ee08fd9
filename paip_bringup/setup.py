"""Build description of paip_bringup (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'paip_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.py')),
        ('share/ament_index/resource_index/paip_verbs', ['resource/paip_verbs/' + PACKAGE]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PaiP developers',
    maintainer_email='paip@example.org',
    description='Whole-graph runner, shared parameters, the paip command, the test harness and the experiments.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'paip = paip_bringup.cli:main',
            'episode_supervisor = paip_bringup.episode_supervisor_node:main',
            'run_graph = paip_bringup.run_graph:main',
            'demo = paip_bringup.demo:main',
            'experiment = paip_bringup.experiments:main',
            'baseline_planner = paip_bringup.baselines.baseline_planner_node:main',
            'bench_baselines = paip_bringup.baselines.bench_baselines:main',
        ],
    },
)
