"""J(q_c) q_dot at a contact point (contact_kinematics) against central differences of poses.

Bullet in the PyPI wheel computes in single precision, so the step is 1e-3 rad (central
differences, error O(dt^2)), not a tiny one.
"""
import numpy as np
import pybullet as pb

from paip_perception.contact_kinematics import ArmKinematics
from paip_perception.frames import ContactReading, TactileFrame
from paip_perception.perception_core import PerceptionCore
from paip_perception.workspace import Workspace

HOME = [1.7632, 1.9331, -0.0579, -2.0014, -0.0759, -0.7950, -1.3041]
NAMES = [f'lbr_iiwa_joint_{i}' for i in range(1, 8)]


def point_world(kin, link_name, local):
    state = pb.getLinkState(kin.body, kin.link_index[link_name], computeForwardKinematics=1,
                            physicsClientId=kin.client)
    rot = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    return np.array(state[4]) + rot @ local


def test_point_velocity_matches_finite_differences():
    kin = ArmKinematics()
    try:
        qd = np.array([0.1, -0.2, 0.15, 0.3, -0.1, 0.2, 0.5])
        local = np.array([0.05, 0.0, 0.02])
        dt = 1e-3
        for link in ('lbr_iiwa_link_7', 'lbr_iiwa_link_6', 'lbr_iiwa_link_5'):
            assert kin.set_state(NAMES, HOME, qd)
            p0 = point_world(kin, link, local)
            v = kin.point_velocity(link, p0)
            kin.set_state(NAMES, list(np.array(HOME) + qd * dt), qd)
            ahead = point_world(kin, link, local)
            kin.set_state(NAMES, list(np.array(HOME) - qd * dt), qd)
            behind = point_world(kin, link, local)
            np.testing.assert_allclose(v, (ahead - behind) / (2 * dt), atol=1e-4)
            assert np.linalg.norm(v) > 0.05
        assert kin.point_velocity('no_such_link', p0) is None
        assert not kin.set_state(NAMES, HOME[:-1], qd)
        assert not kin.set_state(NAMES, [np.nan] * 7, qd)
    finally:
        kin.close()


def test_the_core_sets_the_arm_to_the_joint_state_of_each_frames_stamp():
    """A skin frame meets the joint state of its own stamp, though later ones have arrived."""
    kin = ArmKinematics()
    core = PerceptionCore(Workspace(), kinematics=kin)
    try:
        assert not core.on_joint_state(['no_such_joint'], [0.0], [0.0], 1.0)
        assert not core.on_joint_state(NAMES, [np.nan] * 7, [0.0] * 7, 1.0)
        states = {t: np.array(HOME) + 0.01 * t for t in (1, 2, 3)}
        for t, q in states.items():
            assert core.on_joint_state(NAMES, list(q), [0.0] * 7, t / 240)
        for t in (2, 1, 3):
            touch = ContactReading(3, np.array([0.5, 0.3, 0.1]), np.array([0.0, -1.0, 0.0]),
                                   5.0, 'lbr_iiwa_link_7')
            core.on_tactile(TactileFrame(t / 240, [touch]))
            q_model = [pb.getJointState(kin.body, kin.joint_index[name],
                                        physicsClientId=kin.client)[0] for name in NAMES]
            np.testing.assert_allclose(q_model, states[t], atol=1e-6)
    finally:
        kin.close()
