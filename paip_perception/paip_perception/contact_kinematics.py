"""Velocity of a skin contact point as a point of the link it touches: J(q_c) q_dot (paper IV-A).

The end-effector twist is not the contact's velocity when the contact sits on a link above the
control point: measured in the simulated cabinet, a push with the wrist link (lbr_iiwa_link_6)
moved the contact at 20 mm/s while the control point moved at 55 mm/s (the wrist tilts, joint 7
spins). So the contact velocity comes from the arm's kinematics: a PyBullet DIRECT client that
only holds the same URDF at the same base pose, reset to the measured joint positions and
velocities, gives each link's twist (getLinkState with computeLinkVelocity), and the point's
velocity is v_com + omega x (p - p_com), which is J(q, link, p) q_dot. No Jacobian is written by
hand, and the model is the simulator's own (as paip_control's kinematics does it).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

DEFAULT_URDF = 'kuka_iiwa/model.urdf'
DEFAULT_BASE_XYZ = (0.575, -0.03, 0.25)


class ArmKinematics:
    """Link twists of the arm at a joint state, from a kinematics-only PyBullet client."""

    def __init__(self, urdf: str = DEFAULT_URDF,
                 base_xyz: Sequence[float] = DEFAULT_BASE_XYZ) -> None:
        import pybullet
        import pybullet_data
        self._pb = pybullet
        self.client = pybullet.connect(pybullet.DIRECT)
        path = urdf if urdf.startswith('/') else f'{pybullet_data.getDataPath()}/{urdf}'
        self.body = pybullet.loadURDF(path, list(base_xyz), useFixedBase=True,
                                      physicsClientId=self.client)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, j, physicsClientId=self.client)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        self._links: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.has_state = False

    def close(self) -> None:
        """Disconnect the client."""
        if self._pb.isConnected(self.client):
            self._pb.disconnect(self.client)

    def usable(self, names: Sequence[str], q: Sequence[float], qd: Sequence[float]) -> bool:
        """Whether set_state would take this joint state: the URDF's joints, finite values."""
        if not (len(names) == len(q) == len(qd)) or not names:
            return False
        if not (np.isfinite(np.asarray(q, float)).all()
                and np.isfinite(np.asarray(qd, float)).all()):
            return False
        return all(name in self.joint_index for name in names)

    def set_state(self, names: Sequence[str], q: Sequence[float], qd: Sequence[float]) -> bool:
        """Reset the model to a joint state (names map to the URDF's joints); False if unusable."""
        if not self.usable(names, q, qd):
            return False
        for name, qi, qdi in zip(names, q, qd):
            self._pb.resetJointState(self.body, self.joint_index[name], float(qi), float(qdi),
                                     physicsClientId=self.client)
        self._links.clear()
        self.has_state = True
        return True

    def point_velocity(self, link_name: str, point: np.ndarray) -> np.ndarray | None:
        """World velocity of a point fixed to the named link at the current state, or None."""
        link = self.link_index.get(link_name)
        if link is None or not self.has_state:
            return None
        twist = self._links.get(link)
        if twist is None:
            state = self._pb.getLinkState(self.body, link, computeLinkVelocity=1,
                                          computeForwardKinematics=1,
                                          physicsClientId=self.client)
            twist = (np.array(state[0]), np.array(state[6]), np.array(state[7]))
            self._links[link] = twist
        com, v, omega = twist
        return v + np.cross(omega, np.asarray(point, float) - com)
