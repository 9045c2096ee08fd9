"""A small in-process PyBullet world with the bridge's arm, for testing the control core.

Same URDF, base pose, home posture, joint damping and torque interface as paip_sim_bridge
(docs/architecture.md, "Robot facts"), plus a shelf plane and optional boxes, so the control
law meets real rigid-body dynamics and real contacts without a ROS graph.
"""
from __future__ import annotations

import numpy as np
import pybullet as p
from paip_control.kinematics import resolve_urdf
from paip_control.safety import Contact

BASE_XYZ = (0.575, -0.03, 0.25)
HOME = np.array([1.5708, 1.9279, 0.0, -2.0014, 0.0, -0.7877, 0.0])
JOINT_DAMPING = 0.05
DT_S = 1.0 / 240.0


class ArmSim:
    """The arm under torque control at 240 Hz; contacts give the strongest normal force."""

    def __init__(self) -> None:
        self.client = p.connect(p.DIRECT)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=self.client)
        p.setTimeStep(DT_S, physicsClientId=self.client)
        shelf = p.createCollisionShape(p.GEOM_BOX, halfExtents=[1.0, 1.0, 0.01],
                                       physicsClientId=self.client)
        p.createMultiBody(0.0, shelf, basePosition=[0.575, 0.3, -0.01],
                          physicsClientId=self.client)
        self.robot = p.loadURDF(resolve_urdf('kuka_iiwa/model.urdf'), list(BASE_XYZ),
                                useFixedBase=True, physicsClientId=self.client)
        for j in range(7):
            p.changeDynamics(self.robot, j, jointDamping=JOINT_DAMPING, linearDamping=0.0,
                             angularDamping=0.0, physicsClientId=self.client)
            p.setJointMotorControl2(self.robot, j, p.VELOCITY_CONTROL, force=0.0,
                                    physicsClientId=self.client)
            p.resetJointState(self.robot, j, float(HOME[j]), 0.0, physicsClientId=self.client)
        self.time_s = 0.0

    def add_box(self, center_xy: tuple[float, float], half_xyz: tuple[float, float, float],
                mass_kg: float, friction: float = 0.5) -> int:
        """A box standing on the shelf; mass 0 makes it fixed."""
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half_xyz),
                                       physicsClientId=self.client)
        body = p.createMultiBody(mass_kg, shape, basePosition=[*center_xy, half_xyz[2]],
                                 physicsClientId=self.client)
        p.changeDynamics(body, -1, lateralFriction=friction, contactStiffness=3.0e4,
                         contactDamping=300.0, physicsClientId=self.client)
        return body

    def add_cabinet(self, boxes) -> list[int]:
        """Fixed boxes (reachability.cabinet_boxes: walls, back, top) for the arm's body."""
        bodies = []
        for centre, half in boxes:
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half),
                                           physicsClientId=self.client)
            bodies.append(p.createMultiBody(0.0, shape, basePosition=list(centre),
                                            physicsClientId=self.client))
        return bodies

    def touching(self, bodies: list[int]) -> dict[int, float]:
        """Arm links touching any of ``bodies`` and the largest normal force on each, N."""
        links: dict[int, float] = {}
        for body in bodies:
            for c in p.getContactPoints(bodyA=self.robot, bodyB=body,
                                        physicsClientId=self.client):
                links[c[3]] = max(links.get(c[3], 0.0), c[9])
        return links

    def body_xy(self, body: int) -> np.ndarray:
        pose = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return np.asarray(pose[0][:2])

    def joints(self) -> tuple[np.ndarray, np.ndarray]:
        states = p.getJointStates(self.robot, range(7), physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def contact(self) -> tuple[float, np.ndarray]:
        """Strongest normal force on the arm and its normal (from the object into the arm)."""
        best, normal = 0.0, np.zeros(3)
        for c in p.getContactPoints(bodyA=self.robot, physicsClientId=self.client):
            if c[9] > best:
                best, normal = c[9], np.asarray(c[7])
        return best, normal

    def step(self, tau: np.ndarray) -> None:
        p.setJointMotorControlArray(self.robot, list(range(7)), p.TORQUE_CONTROL,
                                    forces=[float(t) for t in tau], physicsClientId=self.client)
        p.stepSimulation(physicsClientId=self.client)
        self.time_s += DT_S

    def sense_and_update(self, controller):
        """One control cycle's input side: joint state and strongest contact into the controller.

        Returns the controller's CycleResult; the caller decides when its torque is applied.
        """
        q, qd = self.joints()
        controller.set_contact(Contact(*self.contact()), self.time_s)
        return controller.update(q, qd, self.time_s)

    def close(self) -> None:
        p.disconnect(self.client)
