"""The bridge's configuration and scenario generator from its declared parameters, without ROS.

The node (sim_bridge_node) declares the parameters and calls these; an in-process loop (a
replay of a recorded episode against the same world, a benchmark) builds the very same world
from the same values.
"""
from __future__ import annotations

import numpy as np

from paip_bringup.params import ParameterError
from paip_sim_bridge import scenario
from paip_sim_bridge.bridge_core import BridgeConfig
from paip_sim_bridge.episode import EpisodeConfig
from paip_sim_bridge.world import CabinetGeometry


def bridge_config_from_params(p) -> BridgeConfig:
    """BridgeConfig from the parameters (refusing malformed vectors)."""
    for name, n in (('robot_base_xyz', 3), ('home_joint_positions', 7),
                    ('workspace_min_xy', 2), ('workspace_max_xy', 2)):
        value = getattr(p, name)
        if len(value) != n or not all(np.isfinite(value)):
            raise ParameterError(f"parameter '{name}' refused: needs {n} finite numbers")
    lo, hi = tuple(p.workspace_min_xy), tuple(p.workspace_max_xy)
    return BridgeConfig(
        gui=p.gui, physics_hz=p.physics_hz, solver_iterations=p.solver_iterations,
        robot_base_xyz=tuple(p.robot_base_xyz),
        home_joint_positions=tuple(p.home_joint_positions),
        joint_damping=p.joint_damping, ee_height_m=p.ee_height_m,
        proximity_rays=p.proximity_rays, proximity_range_m=p.proximity_range_m,
        proximity_min_range_m=p.proximity_min_range_m, tactile_noise_n=p.tactile_noise_n,
        noise_seed=p.seed, command_timeout_s=p.command_timeout_s,
        cabinet=CabinetGeometry(lo, hi, interior_height_m=p.cabinet_height_m),
        episode=EpisodeConfig(p.success_tolerance_m, p.damage_force_limit_n,
                              p.inoperable_displacement_m, lo, hi, p.workspace_margin_m))


def generator_config(p, seed: int, object_count: int, fixed_probability: float,
                     inoperable_probability: float, target_count: int, shapes: list[str],
                     fill_ratio: float) -> scenario.GeneratorConfig:
    """The generator for one cabinet: these draws, the parameters' placement and cabinet."""
    return scenario.GeneratorConfig(
        seed=seed, object_count=object_count, fixed_probability=fixed_probability,
        inoperable_probability=inoperable_probability,
        target_count=target_count, shapes=tuple(shapes), fill_ratio=fill_ratio,
        target_placement=p.target_placement,
        ee_height_m=p.ee_height_m, workspace_min_xy=tuple(p.workspace_min_xy),
        workspace_max_xy=tuple(p.workspace_max_xy))


def scenario_from_params(p) -> scenario.Scenario:
    """The cabinet the parameters name: their scenario_file, else their seed and counts."""
    if p.scenario_file:
        return scenario.load(p.scenario_file)
    return scenario.generate(generator_config(
        p, p.seed, p.object_count, p.fixed_probability, p.inoperable_probability,
        p.target_count, p.shapes, p.fill_ratio))
