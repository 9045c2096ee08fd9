"""Build description of paip_mapping (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'paip_mapping'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/ament_index/resource_index/paip_verbs', ['resource/paip_verbs/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/weights', glob(PACKAGE + '/weights/*.pt')
         + glob(PACKAGE + '/weights/*.json')),
        ('share/' + PACKAGE + '/weights/ablation', glob(PACKAGE + '/weights/ablation/*.pt')
         + glob(PACKAGE + '/weights/ablation/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PaiP developers',
    maintainer_email='paip@example.org',
    description='GridTopoNet workspace completion and the operational cost map.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'cost_map = paip_mapping.cost_map_node:main',
            'train_gridtoponet = paip_mapping.train:main',
            'eval_gridtoponet = paip_mapping.evaluate:main',
            'gridtoponet_ablation = paip_mapping.ablation:main',
            'bench_mapping = paip_mapping.bench_mapping:main',
        ],
    },
)
