"""The arm-model parameters every node that needs the arm's kinematics declares, in one place.

The controller tracks with the model, the planners keep the arm's body off the cabinet with it
(paip_control.reachability); both must describe the bridge's arm the same way, so they declare
the same rows under the same names and build the model with the same function.
"""
from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import numpy as np

from paip_bringup.params import ParameterError, ParamSpec
from paip_control.impedance import yaw_of_down_rotation
from paip_control.kinematics import ArmModel
from paip_control.reachability import ArmClearance, cabinet_boxes, clearance_on_cells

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
    ParamSpec('tool_tilt_rad', 0.0,
              'The tool axis tilted about world x from pointing down, its top towards the '
              'entrance (-y), rad (0: straight down, the default; 0.1745: 10 degrees): the '
              'controller holds it and the arm reach layer assumes it.',
              min=-0.5, max=0.5),
)


# The cabinet's frame, which every node that keeps the arm's body off it declares alike: the
# planners (the arm reach layer) and the controller (the body guard).
WORKSPACE_MIN = ParamSpec('workspace_min_xy', [0.30, 0.05], 'Workspace lower corner in world, m.')
WORKSPACE_MAX = ParamSpec('workspace_max_xy', [0.85, 0.60], 'Workspace upper corner in world, m.')
CABINET_HEIGHT = ParamSpec('cabinet_height_m', 0.75,
                           'Interior height of the cabinet above the shelf, m.',
                           min=0.05, max=5.0)


def workspace_from_params(p) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) workspace corners, or ParameterError when they are not a box."""
    lo, hi = np.array(p.workspace_min_xy, dtype=float), np.array(p.workspace_max_xy, dtype=float)
    if lo.shape != (2,) or hi.shape != (2,) or np.any(hi <= lo):
        raise ParameterError('workspace_min_xy / workspace_max_xy must be 2 values, min < max')
    return lo, hi


def cabinet_boxes_from_params(p) -> list:
    """The cabinet's walls, back and top (reachability.cabinet_boxes) from the parameters."""
    lo, hi = workspace_from_params(p)
    return cabinet_boxes(lo, hi, p.cabinet_height_m)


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


def arm_clearance_from_params(p, workspace_lo: np.ndarray, resolution_m: float,
                              cells: tuple[int, int]) -> np.ndarray:
    """The arm's clearance to the cabinet at each cell centre, m (clearance_on_cells).

    ``p``: a planner's values (ARM_MODEL_PARAMS, the cabinet's, ``ee_height_m`` and
    ``arm_clearance_sample_m``). One function for the planners' arm reach layer and for offline
    tools that judge where the wrist can stand (``paip target-clearance``), so both see the
    same arm.
    """
    with arm_clearance_of_params(p) as arm:
        return clearance_on_cells(arm, workspace_lo, resolution_m, cells, p.ee_height_m,
                                  p.arm_clearance_sample_m)


@contextmanager
def arm_clearance_of_params(p) -> Iterator[ArmClearance]:
    """ArmClearance on a private arm model built from ``p``, closed on leaving.

    The tool held as the controller holds it (down, its yaw at home, ``tool_tilt_rad``) and
    the cabinet of the parameters: one arm for every offline measure of it.
    """
    model, q_home = arm_model_from_params(p)
    try:
        yield ArmClearance(model, q_home, yaw_of_down_rotation(model.pose(q_home)[1]),
                           cabinet_boxes_from_params(p), tilt_rad=p.tool_tilt_rad)
    finally:
        model.close()


# Where the body's shadow is measured (fractions of the workspace, x then y): the middle of
# the cabinet and towards its corners, away from the walls the arm reach layer forbids.
SHADOW_SAMPLES = ((0.3, 0.4), (0.5, 0.4), (0.7, 0.4), (0.3, 0.7), (0.5, 0.7), (0.7, 0.7))


def arm_body_shadow_from_params(p, height_m: float, step_m: float = 0.01) -> np.ndarray:
    """The arm's body below height_m around the control point: (k, 2) offsets, m.

    The corners of every column ArmClearance.body_shadow finds at SHADOW_SAMPLES (each a
    step_m square), so that their hull is carried with the control point as one shape. At the
    default tool yaw and 24 cm its x extent is the same everywhere (-7 to +10 cm, column
    centres), but its y extent grows with depth, the forearm trailing towards the base: -8 cm
    behind the control point at mid-depth, -10 to -12 cm at the back (y = 0.52 to 0.55 m),
    +9 cm ahead near the entrance (2026-12-24). The samples, at 40 and 70 % of the depth, give
    -9.5 to +7.5 cm; a shadow per depth would be exact where the hull is not.
    """
    lo, hi = workspace_from_params(p)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * (step_m / 2.0)
    with arm_clearance_of_params(p) as arm:
        offsets = np.vstack([
            arm.body_shadow((lo[0] + fx * (hi - lo)[0], lo[1] + fy * (hi - lo)[1],
                             p.ee_height_m), height_m, step_m)
            for fx, fy in SHADOW_SAMPLES])
    return (offsets[:, None, :] + corners[None, :, :]).reshape(-1, 2)
