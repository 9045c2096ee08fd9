"""The KUKA iiwa under joint-torque control: loading, state, command checks and a safe hold.

The bridge applies the torques the controller sends (gravity compensation is the controller's
job), but never raw: ``check_command`` rejects wrong lengths and non-finite values and clamps
over-limit values to the URDF effort limit. With no fresh command the bridge holds the arm with
its own computed-torque joint PD plus gravity compensation (``Arm.hold_torques``).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
import pybullet as pb
import pybullet_data

from paip_sim_bridge.scenario import GRAVITY_M_S2

URDF = 'kuka_iiwa/model.urdf'
EE_LINK = 6
EE_JACOBIAN_LOCAL = (0.0, 0.0, 0.0)  # calculateJacobian takes it in the URDF link frame
ROBOT_BASE_XYZ = (0.575, -0.03, 0.25)
HOME_JOINT_POSITIONS = (1.5708, 1.9279, 0.0, -2.0014, 0.0, -0.7877, 0.0)
ROBOT_FRICTION = 0.1
HOLD_NATURAL_FREQUENCY_RAD_S = 20.0
HOLD_DAMPING_RATIO = 1.0


class CommandStatus(enum.Enum):
    """What ``check_command`` made of an effort command."""

    OK = 'ok'
    CLAMPED = 'clamped'
    BAD_LENGTH = 'bad_length'
    NOT_FINITE = 'not_finite'


@dataclass(frozen=True)
class CheckedCommand:
    """The torques to apply (None when rejected) and why."""

    torques: np.ndarray | None
    status: CommandStatus
    detail: str = ''


def check_command(values: np.ndarray | list[float], effort_limits: np.ndarray) -> CheckedCommand:
    """Reject wrong length or NaN/inf commands, clamp over-limit torques to the effort limits."""
    tau = np.asarray(values, dtype=float).ravel()
    n = len(effort_limits)
    if tau.shape[0] != n:
        return CheckedCommand(None, CommandStatus.BAD_LENGTH,
                              f'expected {n} joint torques, got {tau.shape[0]}')
    if not np.all(np.isfinite(tau)):
        return CheckedCommand(None, CommandStatus.NOT_FINITE,
                              f'non-finite torque at joints {np.flatnonzero(~np.isfinite(tau))}')
    over = np.abs(tau) > effort_limits
    if np.any(over):
        clamped = np.clip(tau, -effort_limits, effort_limits)
        return CheckedCommand(clamped, CommandStatus.CLAMPED,
                              f'torques over the effort limit at joints {np.flatnonzero(over)} '
                              f'(max |tau| {np.max(np.abs(tau)):.1f} N m) clamped')
    return CheckedCommand(tau, CommandStatus.OK)


@dataclass(frozen=True)
class EEState:
    """Pose and twist of the end-effector control point (link 6 frame origin) in world."""

    position: np.ndarray
    orientation: np.ndarray  # quaternion x, y, z, w
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray


class Arm:
    """The iiwa in one client: torque control, joint and end-effector state, hold controller."""

    def __init__(self, client: int, base_xyz: tuple[float, float, float] = ROBOT_BASE_XYZ,
                 joint_damping: float = 0.05, visual: bool = False):
        self.client = client
        # gravity_torques (and so the hold and impedance laws) are Bullet's inverse dynamics,
        # which use the client's gravity; a fresh client has none, and an in-process model arm
        # there would command no gravity compensation (a test controller once let the wrist
        # sag 5 cm onto the shelf in 0.1 s because of it)
        pb.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=client)
        pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        flags = 0 if visual else pb.URDF_IGNORE_VISUAL_SHAPES
        self.body = pb.loadURDF(URDF, list(base_xyz), useFixedBase=True, flags=flags,
                                physicsClientId=client)
        self.joints = list(range(pb.getNumJoints(self.body, physicsClientId=client)))
        infos = [pb.getJointInfo(self.body, j, physicsClientId=client) for j in self.joints]
        self.joint_names = [i[1].decode() for i in infos]
        self.link_names = [i[12].decode() for i in infos]
        self.lower = np.array([i[8] for i in infos])
        self.upper = np.array([i[9] for i in infos])
        self.effort_limits = np.array([i[10] for i in infos])
        self.n = len(self.joints)
        for j in [-1, *self.joints]:
            pb.changeDynamics(self.body, j, lateralFriction=ROBOT_FRICTION,
                              jointDamping=joint_damping, linearDamping=0.0,
                              angularDamping=0.0, physicsClientId=client)
        pb.setJointMotorControlArray(self.body, self.joints, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * self.n, physicsClientId=client)
        self.applied = np.zeros(self.n)

    def reset(self, q: np.ndarray | tuple[float, ...]) -> None:
        """Teleport to joint positions q at rest (scenario load and reset only)."""
        for j, value in zip(self.joints, q):
            pb.resetJointState(self.body, j, float(value), 0.0, physicsClientId=self.client)
        self.applied = np.zeros(self.n)

    def set_state(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Put this model at a measured state (to compute torques for another simulator)."""
        for j, value, rate in zip(self.joints, q, dq):
            pb.resetJointState(self.body, j, float(value), float(rate),
                               physicsClientId=self.client)

    def apply_torques(self, tau: np.ndarray) -> None:
        """Send joint torques for the next physics step (already checked)."""
        self.applied = np.asarray(tau, dtype=float)
        pb.setJointMotorControlArray(self.body, self.joints, pb.TORQUE_CONTROL,
                                     forces=self.applied.tolist(), physicsClientId=self.client)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions and velocities (URDF order)."""
        states = pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return (np.array([s[0] for s in states]), np.array([s[1] for s in states]))

    def ee_state(self) -> EEState:
        """Pose and twist of the control point (the frame origin, not the centre of mass)."""
        ls = pb.getLinkState(self.body, EE_LINK, computeLinkVelocity=1,
                             computeForwardKinematics=1, physicsClientId=self.client)
        com, frame = np.array(ls[0]), np.array(ls[4])
        omega = np.array(ls[7])
        velocity = np.array(ls[6]) + np.cross(omega, frame - com)
        return EEState(frame, np.array(ls[5]), velocity, omega)

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear and angular Jacobians (3 x n each) of the control point."""
        zeros = [0.0] * self.n
        lin, ang = pb.calculateJacobian(self.body, EE_LINK, list(EE_JACOBIAN_LOCAL),
                                        q.tolist(), zeros, zeros, physicsClientId=self.client)
        return np.array(lin), np.array(ang)

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Torques that hold the arm still against gravity at q."""
        zeros = [0.0] * self.n
        return np.array(pb.calculateInverseDynamics(self.body, q.tolist(), zeros, zeros,
                                                    physicsClientId=self.client))

    def hold_torques(self, q_hold: np.ndarray) -> np.ndarray:
        """Computed-torque joint PD to q_hold plus gravity: the bridge's own safe hold.

        M(q) (wn^2 e - 2 zeta wn dq) + g(q) gives every joint the same 20 rad/s critically damped
        response, stable at 240 Hz whatever the joint's inertia (plain per-joint gains are not).
        """
        q, dq = self.joint_state()
        mass = np.array(pb.calculateMassMatrix(self.body, q.tolist(),
                                               physicsClientId=self.client))
        wn, zeta = HOLD_NATURAL_FREQUENCY_RAD_S, HOLD_DAMPING_RATIO
        accel = wn * wn * (np.asarray(q_hold) - q) - 2.0 * zeta * wn * dq
        tau = mass @ accel + self.gravity_torques(q)
        return np.clip(tau, -self.effort_limits, self.effort_limits)

    def impedance_torques(self, target_xyz: np.ndarray, stiffness_n_m: float = 600.0,
                          damping_n_s_m: float = 40.0, force_limit_n: float = 60.0,
                          rotation_stiffness: float = 30.0, rotation_damping: float = 2.0,
                          q_rest: np.ndarray | None = None) -> np.ndarray:
        """A plain Cartesian impedance law with gravity compensation and tool-down hold.

        For in-process users (tests, benchmarks that push objects): not the project's
        controller (that is paip_control), just enough to drive the control point somewhere.
        """
        q, dq = self.joint_state()
        ee = self.ee_state()
        jl, ja = self.jacobian(q)
        force = stiffness_n_m * (np.asarray(target_xyz) - ee.position)
        norm = np.linalg.norm(force)
        if norm > force_limit_n:
            force *= force_limit_n / norm
        force -= damping_n_s_m * ee.linear_velocity
        rot = np.array(pb.getMatrixFromQuaternion(ee.orientation.tolist())).reshape(3, 3)
        error = np.cross(rot[:, 2], [0.0, 0.0, -1.0])
        moment = rotation_stiffness * error - rotation_damping * ee.angular_velocity
        tau = jl.T @ force + ja.T @ moment + self.gravity_torques(q)
        jac = np.vstack([jl, ja])
        null = np.eye(self.n) - np.linalg.pinv(jac) @ jac
        rest = np.asarray(HOME_JOINT_POSITIONS if q_rest is None else q_rest)
        tau += null @ (5.0 * (rest - q) - 0.5 * dq)
        return np.clip(tau, -self.effort_limits, self.effort_limits)
