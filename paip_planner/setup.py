"""Build description of paip_planner (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'paip_planner'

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
    package_data={PACKAGE: ['weights/*.pt']},
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PaiP developers',
    maintainer_email='paip@example.org',
    description='Motion intention and OMPL RRT-Connect interactive planning on the operational cost map, with the planner benchmark.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'interactive_planner = paip_planner.interactive_planner_node:main',
            'bench_planners = paip_planner.bench_planners:main',
            'train_sampler = paip_planner.learned_sampler:main',
            'bench_planner_node = paip_planner.bench_planner_node:main',
        ],
    },
)
