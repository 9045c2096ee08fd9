"""The arm's clearance map against the simulated controller and a simulated cabinet."""
import numpy as np
import pytest
from control_sim import BASE_XYZ, HOME, ArmSim
from paip_control.impedance import ImpedanceGains, Target, compute_torque, yaw_of_down_rotation
from paip_control.kinematics import ArmModel
from paip_control.reachability import ArmClearance, cabinet_boxes, clearance_on_cells

WORKSPACE = ((0.30, 0.05), (0.85, 0.60))
HEIGHT_M = 0.10
ELBOW_LINK = 2          # lbr_iiwa_link_3
ELBOW_ON_WALL = (0.36, 0.33, HEIGHT_M)   # end effector 6 cm from the left wall, mid-depth
MID_CABINET = (0.575, 0.30, HEIGHT_M)


@pytest.fixture(scope='module')
def arm():
    model = ArmModel(base_xyz=BASE_XYZ)
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    yield ArmClearance(model, HOME, yaw, cabinet_boxes(*WORKSPACE, 0.75))
    model.close()


def drive(sim: ArmSim, goal, seconds: float) -> np.ndarray:
    """The impedance law pulling the arm to goal (reference 3 cm ahead at most)."""
    model = ArmModel(base_xyz=BASE_XYZ)
    gains = ImpedanceGains(stiffness_n_m=np.array([300.0, 300.0, 600.0]))
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    for _ in range(int(seconds * 240)):
        q, qd = sim.joints()
        state = model.state(q, qd)
        gap = np.asarray(goal) - state.x
        ref = state.x + gap * min(1.0, 0.03 / max(float(np.linalg.norm(gap)), 1e-9))
        sim.step(compute_torque(state, Target(x=ref, xd=np.zeros(3), yaw_rad=yaw, q_home=HOME),
                                gains).tau)
    model.close()
    return sim.joints()[0]


@pytest.mark.parametrize('goal', [(0.50, 0.20, HEIGHT_M), (0.70, 0.45, HEIGHT_M)])
def test_the_solved_posture_is_where_the_controller_comes_to_rest(arm, goal):
    sim = ArmSim()
    try:
        q_sim = drive(sim, goal, 8.0)
    finally:
        sim.close()
    posture = arm.posture(goal)
    assert posture.position_error_m < 1e-3
    np.testing.assert_allclose(posture.q, q_sim, atol=0.02)
    assert abs(posture.clearance_m - arm.clearance(q_sim)) < 0.003


def test_the_map_predicts_where_the_elbow_meets_the_wall(arm):
    near_wall, middle = arm.posture(ELBOW_ON_WALL), arm.posture(MID_CABINET)
    assert near_wall.clearance_m < 0.0 < 0.03 < middle.clearance_m
    assert arm.closest(near_wall.q)[1] == ELBOW_LINK
    for goal, expect_contact in ((MID_CABINET, False), (ELBOW_ON_WALL, True)):
        sim = ArmSim()
        try:
            walls = sim.add_cabinet(cabinet_boxes(*WORKSPACE, 0.75))
            drive(sim, goal, 6.0)
            touching = set(sim.touching(walls))
        finally:
            sim.close()
        assert (ELBOW_LINK in touching) == expect_contact, (goal, touching)


def test_clearance_on_cells_is_the_map_layout(arm):
    n, res = 20, 0.0275
    cells = clearance_on_cells(arm, WORKSPACE[0], res, (n, n), HEIGHT_M, 0.05)
    assert cells.shape == (n, n)

    def cell(x, y):
        return cells[int((y - WORKSPACE[0][1]) / res), int((x - WORKSPACE[0][0]) / res)]
    assert cell(*ELBOW_ON_WALL[:2]) < 0.0 and cell(*MID_CABINET[:2]) > 0.03
    # rows are y: the back rows (the back panel) are forbidden, the front ones are not
    assert np.all(cells[-1] < 0.01) and cells[2, n // 2] > 0.03
