"""Cartesian impedance law with null-space posture, orientation hold and torque saturation.

    tau = J^T [K e_x + D (xd_ref - xd) ; K_r e_r - D_r w] + N^T (K_n (q_home - q) - d_n M qd)
          + g(q) + C(q, qd) qd,    clipped per joint to the torque limits,

where J is the 6 x n Jacobian of the control point, e_x the position error, e_r the rotation
(axis times angle) from the current to the desired orientation (tool pointing down, yaw held),
and N^T = I - J^T Jbar^T the dynamically consistent null-space projector with
Jbar = M^-1 J^T (J M^-1 J^T)^-1, so the posture term does not disturb the end effector.

Why a damping guard: the simulator applies the torque explicitly for one 1/240 s step, so a
velocity feedback -B qd is only stable while dt * eig(M^-1 B) < 2 (the notes measured the KUKA's
last joint diverging above about 0.29 N m s/rad). The law computes B, and scales it down when its
largest eigenvalue passes ``damping_dt_limit``. Its default, 0.3, is far below the bound of 2
because the command reaches the arm late: with d steps of delay the bound falls (about 1, 0.62,
0.45 for d = 1, 2, 3); measured with the bridge in-process, the default gains stay stable up to
4 steps of delay and diverge at 6, while the earlier 1.0 limit diverged at 2.

Why the null-space damping is a rate d_n (1/s) on M qd, not a joint damping D_n qd: the self-
motion (the elbow's swing, 1-D for the 6-D task) moves the heavy shoulder and the light wrist
together, so one N m s/rad is far too little for the first and too much for the second; the
explicit-step bound capped the old D_n at 0.5 N m s/rad, and a 1 rad/s self-motion then still
swung at 0.1 rad/s after 5 s (a contact on the forearm in the Fig. 8 cabinet pumped it up to
the runaway stop). N^T M = M - J^T Lambda J is symmetric, and M^-1 (d_n N^T M) has d_n on the
null space, so every self-motion decays at d_n whatever its inertia, within dt * d_n < 0.3.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paip_control.kinematics import ArmState


def down_rotation(yaw_rad: float) -> np.ndarray:
    """Orientation with the tool axis (link z) pointing along world -z, turned by yaw."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    flip = np.diag([1.0, -1.0, -1.0])   # rotation by pi about x: z -> -z
    return rz @ flip


def tool_rotation(yaw_rad: float, tilt_rad: float = 0.0) -> np.ndarray:
    """The tool-down orientation turned by yaw, then tilted about world x by tilt_rad.

    A positive tilt leans the wrist's top towards -y, the cabinet's entrance and the arm's
    base. Why: tool down, the arm's body widens above the control point (5.3 cm ahead of it at
    its own height, 6.0 cm at 4 cm above it, 6.7 cm at 8 cm; ray casts on the model), and the
    objects are touched there, so an object pushed straight back must clear the target by that
    much more; at 10 degrees the front stays within 5.3 cm up to 8 cm above the control point.
    """
    c, s = np.cos(tilt_rad), np.sin(tilt_rad)
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return tilt @ down_rotation(yaw_rad)


def tool_tilt_of(rot: np.ndarray) -> float:
    """The tilt about world x of an orientation's tool axis (tool_rotation's tilt_rad), rad."""
    axis = rot[:, 2]
    return float(np.arctan2(axis[1], -axis[2]))


def yaw_of_down_rotation(rot: np.ndarray) -> float:
    """The yaw of a tool-down orientation: the heading of its x axis in the world plane."""
    return float(np.arctan2(rot[1, 0], rot[0, 0]))


def rotation_error(rot_desired: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Axis times angle (world frame) of the rotation that takes ``rot`` to ``rot_desired``."""
    r = rot_desired @ rot.T
    vee = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    sin_a = 0.5 * np.linalg.norm(vee)
    cos_a = 0.5 * (np.trace(r) - 1.0)
    angle = np.arctan2(sin_a, cos_a)
    if sin_a < 1e-9:
        return 0.5 * vee
    return angle * vee / (2.0 * sin_a)


@dataclass
class ImpedanceGains:
    """Gains and limits of the law (SI units; world-frame axes).

    The spring force is clamped (in the shelf plane and vertically apart): it bounds the push
    on anything the arm meets, whatever the distance between reference and arm.
    """

    stiffness_n_m: np.ndarray = field(default_factory=lambda: np.array([400.0, 400.0, 800.0]))
    damping_ns_m: np.ndarray = field(default_factory=lambda: np.array([40.0, 40.0, 60.0]))
    rot_stiffness_nm_rad: np.ndarray = field(
        default_factory=lambda: np.array([15.0, 15.0, 3.0]))
    rot_damping_nms_rad: np.ndarray = field(default_factory=lambda: np.array([0.3, 0.3, 0.05]))
    nullspace_stiffness_nm_rad: float = 10.0
    nullspace_damping_rate_1_s: float = 10.0
    max_planar_force_n: float = 10.0
    max_vertical_force_n: float = 30.0
    torque_limits_nm: np.ndarray = field(
        default_factory=lambda: np.array([176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0]))
    damping_dt_limit: float = 0.3
    dt_s: float = 1.0 / 240.0


@dataclass(frozen=True)
class Target:
    """What the law tracks: control-point position and velocity, tool yaw, joint posture."""

    x: np.ndarray            # (3,) desired position, m
    xd: np.ndarray           # (3,) desired velocity (feed-forward), m/s
    yaw_rad: float           # desired tool yaw (tool pointing down)
    q_home: np.ndarray       # (n,) null-space posture, rad
    tilt_rad: float = 0.0    # the tool axis tilted about world x (tool_rotation)
    planar_force_limit_n: float | None = None   # this cycle's planar clamp (None: the gains')


@dataclass(frozen=True)
class Command:
    """The torque and what led to it (for diagnostics and tests)."""

    tau: np.ndarray          # (n,) saturated joint torques, N m
    saturated: bool          # some joint hit its torque limit
    damping_scale: float     # 1.0 unless the damping guard scaled B down
    position_error_m: np.ndarray   # (3,) x_d - x
    rotation_error_rad: np.ndarray  # (3,)


def _nullspace_projector_t(jac: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """N^T = I - J^T Jbar^T with Jbar the inertia-weighted (dynamically consistent) inverse."""
    m_inv = np.linalg.inv(mass)
    lam = np.linalg.pinv(jac @ m_inv @ jac.T, rcond=1e-6)
    jbar = m_inv @ jac.T @ lam
    return np.eye(mass.shape[0]) - jac.T @ jbar.T


def damping_matrix(state: ArmState, gains: ImpedanceGains, n_t: np.ndarray) -> np.ndarray:
    """B such that the law's velocity feedback is -B qd (task-space and null-space parts)."""
    d_task = np.concatenate([gains.damping_ns_m, gains.rot_damping_nms_rad])
    return (state.jac.T @ (d_task[:, None] * state.jac)
            + gains.nullspace_damping_rate_1_s * (n_t @ state.mass))


def damping_guard(state: ArmState, b: np.ndarray, gains: ImpedanceGains) -> float:
    """Factor (<= 1) that keeps dt * max eig(M^-1 B) under the configured limit."""
    eig = np.linalg.eigvals(np.linalg.solve(state.mass, b))
    peak = float(np.max(eig.real)) * gains.dt_s
    if peak <= gains.damping_dt_limit:
        return 1.0
    return gains.damping_dt_limit / peak


def compute_torque(state: ArmState, target: Target, gains: ImpedanceGains,
                   extra_tau: np.ndarray | None = None) -> Command:
    """The impedance torque for one control cycle.

    ``extra_tau`` (n,) is added before saturation (the body guard's repulsion).
    """
    e_x = target.x - state.x
    force_k = gains.stiffness_n_m * e_x
    limit_n = (gains.max_planar_force_n if target.planar_force_limit_n is None
               else min(gains.max_planar_force_n, max(0.0, target.planar_force_limit_n)))
    planar = float(np.linalg.norm(force_k[:2]))
    if planar > limit_n:
        force_k[:2] *= limit_n / planar
    force_k[2] = np.clip(force_k[2], -gains.max_vertical_force_n, gains.max_vertical_force_n)
    e_r = rotation_error(tool_rotation(target.yaw_rad, target.tilt_rad), state.rot)
    wrench_k = np.concatenate([force_k + gains.damping_ns_m * target.xd,
                               gains.rot_stiffness_nm_rad * e_r])
    n_t = _nullspace_projector_t(state.jac, state.mass)
    b = damping_matrix(state, gains, n_t)
    scale = damping_guard(state, b, gains)
    posture = gains.nullspace_stiffness_nm_rad * (target.q_home - state.q)
    tau = state.jac.T @ wrench_k + n_t @ posture - scale * (b @ state.qd) + state.bias
    if extra_tau is not None:
        tau = tau + extra_tau
    limits = gains.torque_limits_nm
    clipped = np.clip(tau, -limits, limits)
    return Command(tau=clipped, saturated=bool(np.any(clipped != tau)), damping_scale=scale,
                   position_error_m=e_x, rotation_error_rad=e_r)
