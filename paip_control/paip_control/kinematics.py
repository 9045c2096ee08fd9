"""Kinematics and rigid-body dynamics of the arm from PyBullet, in a client of its own.

The controller needs J(q), g(q) + C(q, qd) qd, M(q) and the pose of the control point. A
kinematics-only PyBullet DIRECT client that loads the same URDF at the same base pose as the
simulator gives all of them from one well-tested library (calculateJacobian,
calculateInverseDynamics, calculateMassMatrix, getLinkState), so no Jacobian is written by hand
and the model cannot drift from the simulated arm. The client never steps physics: it is only
reset to the measured joint state and queried.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pybullet
import pybullet_data

DEFAULT_URDF = 'kuka_iiwa/model.urdf'


def resolve_urdf(urdf: str) -> str:
    """An absolute URDF path; a relative one is looked up in pybullet_data (as the bridge does)."""
    if urdf.startswith('/'):
        return urdf
    return f'{pybullet_data.getDataPath()}/{urdf}'


@dataclass(frozen=True)
class ArmState:
    """Everything the impedance law needs at one joint state, all in the world frame."""

    q: np.ndarray          # (n,) joint positions, rad
    qd: np.ndarray         # (n,) joint velocities, rad/s
    x: np.ndarray          # (3,) control-point position, m
    rot: np.ndarray        # (3, 3) control-point orientation (columns: link axes in world)
    jac: np.ndarray        # (6, n) [linear; angular] Jacobian of the control point
    bias: np.ndarray       # (n,) g(q) + C(q, qd) qd (or g(q) alone), N m
    mass: np.ndarray       # (n, n) joint-space inertia M(q)

    @property
    def xd(self) -> np.ndarray:
        """Control-point linear velocity J_v qd, m/s (consistent with q, qd by construction)."""
        return self.jac[:3] @ self.qd

    @property
    def omega(self) -> np.ndarray:
        """Control-point angular velocity J_w qd, rad/s."""
        return self.jac[3:] @ self.qd


class ArmModel:
    """The arm's kinematics and dynamics, evaluated at a given joint state.

    Joints are the URDF's movable joints in URDF order. The control point is the origin of the
    URDF frame of link ``ee_link_index`` shifted by ``ee_offset_m`` in that frame (the bridge's
    /paip/ee_odom point when the offsets agree).
    """

    def __init__(self, urdf: str = DEFAULT_URDF,
                 base_xyz: Sequence[float] = (0.0, 0.0, 0.0),
                 base_rpy: Sequence[float] = (0.0, 0.0, 0.0),
                 ee_link_index: int = 6,
                 ee_offset_m: Sequence[float] = (0.0, 0.0, 0.0),
                 use_inertia_from_file: bool = False) -> None:
        self._client = pybullet.connect(pybullet.DIRECT)
        flags = pybullet.URDF_USE_INERTIA_FROM_FILE if use_inertia_from_file else 0
        orn = pybullet.getQuaternionFromEuler(list(base_rpy))
        self._robot = pybullet.loadURDF(
            resolve_urdf(urdf), list(base_xyz), orn, useFixedBase=True, flags=flags,
            physicsClientId=self._client)
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=self._client)
        self._joints = [j for j in range(self._num_joints())
                        if self._joint_info(j)[2] != pybullet.JOINT_FIXED]
        if not 0 <= ee_link_index < self._num_joints():
            raise ValueError(f'ee_link_index {ee_link_index} outside the arm\'s '
                             f'{self._num_joints()} links')
        self.ee_link_index = ee_link_index
        self._ee_offset = np.asarray(ee_offset_m, dtype=float)
        # Measured with pybullet 3.2.7 (test_jacobian_matches_finite_differences...):
        # calculateJacobian's localPosition is taken in the link's URDF frame, not around its
        # centre of mass as the quickstart guide says; [0, 0, 0] is the frame origin.
        self._jac_point = [float(v) for v in self._ee_offset]
        self.joint_names = [self._joint_info(j)[1].decode() for j in self._joints]
        self.lower = np.array([self._joint_info(j)[8] for j in self._joints])
        self.upper = np.array([self._joint_info(j)[9] for j in self._joints])
        self.effort_limits = np.array([self._joint_info(j)[10] for j in self._joints])

    @property
    def client(self) -> int:
        """The private PyBullet client (for queries beside the arm, e.g. closest points)."""
        return self._client

    @property
    def robot(self) -> int:
        """The arm's body id in that client."""
        return self._robot

    @property
    def dof(self) -> int:
        """Number of movable joints."""
        return len(self._joints)

    def close(self) -> None:
        """Disconnect the private PyBullet client."""
        if self._client is not None and pybullet.isConnected(self._client):
            pybullet.disconnect(self._client)
        self._client = None

    def _num_joints(self) -> int:
        return pybullet.getNumJoints(self._robot, physicsClientId=self._client)

    def _joint_info(self, j: int) -> tuple:
        return pybullet.getJointInfo(self._robot, j, physicsClientId=self._client)

    def _set(self, q: np.ndarray) -> None:
        for j, value in zip(self._joints, q):
            pybullet.resetJointState(self._robot, j, float(value), 0.0,
                                     physicsClientId=self._client)

    def pose(self, q: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics: control-point position (3,) and rotation matrix (3, 3)."""
        self._set(np.asarray(q, dtype=float))
        return self._pose_now()

    def _pose_now(self) -> tuple[np.ndarray, np.ndarray]:
        state = pybullet.getLinkState(self._robot, self.ee_link_index,
                                      computeForwardKinematics=1,
                                      physicsClientId=self._client)
        pos, orn = state[4], state[5]
        rot = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.asarray(pos) + rot @ self._ee_offset, rot

    def jacobian(self, q: Sequence[float]) -> np.ndarray:
        """The (6, n) geometric Jacobian [J_v; J_w] of the control point in the world frame."""
        qs = [float(v) for v in q]
        zeros = [0.0] * len(qs)
        jv, jw = pybullet.calculateJacobian(self._robot, self.ee_link_index, self._jac_point,
                                            qs, zeros, zeros, physicsClientId=self._client)
        return np.vstack([np.asarray(jv), np.asarray(jw)])

    def point_jacobian(self, q: Sequence[float], link: int,
                       world_point: Sequence[float]) -> np.ndarray:
        """The (3, n) translational Jacobian of a material point of ``link`` at q (world)."""
        qs = [float(v) for v in q]
        self._set(np.asarray(qs))
        state = pybullet.getLinkState(self._robot, link, computeForwardKinematics=1,
                                      physicsClientId=self._client)
        rot = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        local = rot.T @ (np.asarray(world_point, dtype=float) - np.asarray(state[4]))
        zeros = [0.0] * len(qs)
        jv, _ = pybullet.calculateJacobian(self._robot, link, [float(v) for v in local],
                                           qs, zeros, zeros, physicsClientId=self._client)
        return np.asarray(jv)

    def inverse_dynamics(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """g(q) + C(q, qd) qd: the torque that holds the arm's current motion unaccelerated."""
        qs = [float(v) for v in q]
        return np.asarray(pybullet.calculateInverseDynamics(
            self._robot, qs, [float(v) for v in qd], [0.0] * len(qs),
            physicsClientId=self._client))

    def gravity(self, q: Sequence[float]) -> np.ndarray:
        """g(q), N m."""
        return self.inverse_dynamics(q, np.zeros(len(q)))

    def mass_matrix(self, q: Sequence[float]) -> np.ndarray:
        """M(q), the joint-space inertia matrix."""
        return np.asarray(pybullet.calculateMassMatrix(
            self._robot, [float(v) for v in q], physicsClientId=self._client))

    def state(self, q: Sequence[float], qd: Sequence[float],
              coriolis: bool = True) -> ArmState:
        """All model quantities at (q, qd), with one reset of the private client."""
        q_arr = np.asarray(q, dtype=float)
        qd_arr = np.asarray(qd, dtype=float)
        self._set(q_arr)
        x, rot = self._pose_now()
        bias = self.inverse_dynamics(q_arr, qd_arr if coriolis else np.zeros_like(qd_arr))
        return ArmState(q=q_arr, qd=qd_arr, x=x, rot=rot, jac=self.jacobian(q_arr),
                        bias=bias, mass=self.mass_matrix(q_arr))
