"""The arm-model parameters every node that needs the arm's kinematics declares, in one place.

The controller tracks with the model, the planners keep the arm's body off the cabinet with it
(paip_control.reachability); both must describe the bridge's arm the same way, so they declare
the same rows under the same names and build the model with the same function.
"""
from __future__ import annotations

import numpy as np

from paip_bringup.params import ParameterError, ParamSpec
from paip_control.kinematics import ArmModel

HOME = [1.5708, 1.9279, 0.0, -2.0014, 0.0, -0.7877, 0.0]

ARM_MODEL_PARAMS = (
    ParamSpec('urdf', 'kuka_iiwa/model.urdf',
              'Arm URDF, relative to pybullet_data or absolute; must be the bridge\'s.',
              read_only=True),
    ParamSpec('robot_base_xyz', [0.575, -0.03, 0.25], 'Base position in world, m (the bridge\'s).',
              read_only=True),
    ParamSpec('robot_base_rpy', [0.0, 0.0, 0.0], 'Base roll, pitch, yaw in world, rad.',
              read_only=True),
    ParamSpec('ee_link_index', 6, 'PyBullet link index of the control point.', 0, 64,
              read_only=True),
    ParamSpec('ee_offset_m', [0.0, 0.0, 0.0],
              'Control point in the frame of that link, m (0: the link frame origin).',
              read_only=True),
    ParamSpec('home_joint_positions', HOME, 'Null-space posture (the bridge\'s home), rad.'),
)


def vector_param(values: list, name: str, length: int) -> np.ndarray:
    """A list parameter as an array of the expected length, or ParameterError naming it."""
    if len(values) != length:
        raise ParameterError(f"parameter '{name}' refused: {len(values)} values, "
                             f'expected {length}.')
    return np.asarray(values, dtype=float)


def arm_model_from_params(p) -> tuple[ArmModel, np.ndarray]:
    """The arm model and the home posture from declared ARM_MODEL_PARAMS values."""
    model = ArmModel(p.urdf, vector_param(p.robot_base_xyz, 'robot_base_xyz', 3),
                     vector_param(p.robot_base_rpy, 'robot_base_rpy', 3), p.ee_link_index,
                     vector_param(p.ee_offset_m, 'ee_offset_m', 3))
    try:
        q_home = vector_param(p.home_joint_positions, 'home_joint_positions', model.dof)
    except ParameterError:
        model.close()
        raise
    return model, q_home
