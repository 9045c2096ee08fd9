"""The impedance controller from the node's declared parameters, without ROS.

The node (impedance_controller_node) declares the parameters and calls this; an in-process
loop (a replay of a recorded episode's plans against the bridge's own world, a benchmark) builds
the very same controller from the same values, so what it measures is what the graph runs.
"""
from __future__ import annotations

import numpy as np

from paip_bringup.params import ParameterError
from paip_control.arm_params import (arm_model_from_params, cabinet_boxes_from_params,
                                     vector_param)
from paip_control.body_guard import BodyGuard, BodyGuardConfig
from paip_control.controller import ControllerConfig, ImpedanceController
from paip_control.impedance import ImpedanceGains, yaw_of_down_rotation
from paip_control.kinematics import ArmModel
from paip_control.reachability import ArmClearance
from paip_control.safety import SafetyConfig


def gains_from_params(p, dof: int) -> ImpedanceGains:
    """The impedance law's gains (refusing a planar stiffness that is not positive)."""
    gains = ImpedanceGains(
        stiffness_n_m=vector_param(p.stiffness_n_m, 'stiffness_n_m', 3),
        damping_ns_m=vector_param(p.damping_ns_m, 'damping_ns_m', 3),
        rot_stiffness_nm_rad=vector_param(p.rot_stiffness_nm_rad, 'rot_stiffness_nm_rad', 3),
        rot_damping_nms_rad=vector_param(p.rot_damping_nms_rad, 'rot_damping_nms_rad', 3),
        nullspace_stiffness_nm_rad=p.nullspace_stiffness_nm_rad,
        nullspace_damping_rate_1_s=p.nullspace_damping_rate_1_s,
        max_planar_force_n=p.max_planar_force_n, max_vertical_force_n=p.max_vertical_force_n,
        torque_limits_nm=vector_param(p.torque_limits_nm, 'torque_limits_nm', dof),
        damping_dt_limit=p.damping_dt_limit, dt_s=p.physics_dt_s)
    if np.any(gains.stiffness_n_m[:2] <= 0.0):
        raise ParameterError("parameter 'stiffness_n_m' refused: x and y must be > 0.")
    return gains


def body_guard_from_params(p, model: ArmModel, q_home: np.ndarray) -> BodyGuard | None:
    """The repulsion that keeps the arm's body off the cabinet (None: body_guard_distance_m 0)."""
    if p.body_guard_distance_m <= 0.0:
        return None
    yaw = yaw_of_down_rotation(model.pose(q_home)[1])
    clearance = ArmClearance(model, q_home, yaw, cabinet_boxes_from_params(p),
                             tilt_rad=p.tool_tilt_rad)
    return BodyGuard(clearance, BodyGuardConfig(
        activation_distance_m=p.body_guard_distance_m,
        stiffness_n_m=p.body_guard_stiffness_n_m, damping_ns_m=p.body_guard_damping_ns_m,
        max_force_n=p.body_guard_max_force_n,
        braking_distance_m=p.body_guard_braking_distance_m,
        damping_rate_limit_1_s=p.body_guard_damping_rate_limit_1_s))


def controller_from_params(p) -> ImpedanceController:
    """The controller, its arm model (``.model``, close it when done) and its body guard."""
    model, q_home = arm_model_from_params(p)
    try:
        safety = SafetyConfig(
            force_limit_n=p.force_limit_n, slowdown_fraction=p.slowdown_fraction,
            backoff_fraction=p.backoff_fraction, resume_fraction=p.resume_fraction,
            backoff_speed_m_s=p.backoff_speed_m_s, backoff_distance_m=p.backoff_distance_m)
        config = ControllerConfig(
            q_home=q_home,
            ee_height_m=p.ee_height_m, tool_tilt_rad=p.tool_tilt_rad,
            tool_tilt_rate_rad_s=p.tool_tilt_rate_rad_s,
            tool_tilt_trigger=p.tool_tilt_trigger, tool_tilt_contact_n=p.tool_tilt_contact_n,
            tool_tilt_held_s=p.tool_tilt_held_s,
            speed_m_s=p.speed_m_s, accel_m_s2=p.accel_m_s2,
            plan_timeout_s=p.plan_timeout_s, tactile_timeout_s=p.tactile_timeout_s,
            compensate_coriolis=p.compensate_coriolis, runaway_speed_rad_s=p.runaway_speed_rad_s,
            resume_speed_rad_s=p.resume_speed_rad_s, end_tolerance_m=p.end_tolerance_m,
            end_press_rate_m_s=p.end_press_rate_m_s, end_press_limit_m=p.end_press_limit_m,
            body_yield_distance_m=p.body_yield_distance_m,
            body_press_scaling=p.body_press_scaling,
            gains=gains_from_params(p, model.dof),
            safety=safety)
        return ImpedanceController(model, config, body_guard_from_params(p, model, q_home))
    except Exception:
        model.close()
        raise
