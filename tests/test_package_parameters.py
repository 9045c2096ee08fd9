"""Each package's YAML lists exactly what its node declares, with the declared defaults.

`ros2 run` without a parameters file and a launch with the package's YAML must give the same
node: a default changed in one place and not the other (it happened with the body guard's
first parameters) would otherwise pass every other test.
"""
import importlib
import pathlib

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
SET_BY_RCLPY = {'use_sim_time'}
PACKAGE_NODES = {
    'paip_sim_bridge': 'paip_sim_bridge.sim_bridge_node',
    'paip_perception': 'paip_perception.tactile_estimator_node',
    'paip_mapping': 'paip_mapping.cost_map_node',
    'paip_planner': 'paip_planner.interactive_planner_node',
    'paip_control': 'paip_control.impedance_controller_node',
}


@pytest.mark.parametrize('package', sorted(PACKAGE_NODES))
def test_the_package_yaml_is_the_node_declaration(package):
    sections = yaml.safe_load((ROOT / package / 'config' / f'{package}.yaml').read_text())
    listed = {}
    for section in sections.values():
        listed.update(section['ros__parameters'])
    declared = {spec.name: spec.default
                for spec in importlib.import_module(PACKAGE_NODES[package]).PARAMS}
    assert set(listed) - SET_BY_RCLPY - set(declared) == set(), 'listed but not declared'
    assert set(declared) - set(listed) == set(), 'declared but not listed'
    differing = {name: (listed[name], default) for name, default in declared.items()
                 if listed[name] != default}
    assert differing == {}, 'YAML value vs declared default'
