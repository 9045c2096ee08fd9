"""The arm's clearance map against the simulated controller and a simulated cabinet."""
import numpy as np
import pybullet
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
TILT_RAD = np.radians(10.0)


@pytest.fixture(scope='module')
def arm():
    model = ArmModel(base_xyz=BASE_XYZ)
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    yield ArmClearance(model, HOME, yaw, cabinet_boxes(*WORKSPACE, 0.75))
    model.close()


def drive(sim: ArmSim, goal, seconds: float, tilt_rad: float = 0.0) -> np.ndarray:
    """The impedance law pulling the arm to goal (reference 3 cm ahead at most)."""
    model = ArmModel(base_xyz=BASE_XYZ)
    gains = ImpedanceGains(stiffness_n_m=np.array([300.0, 300.0, 600.0]))
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    for _ in range(int(seconds * 240)):
        q, qd = sim.joints()
        state = model.state(q, qd)
        gap = np.asarray(goal) - state.x
        ref = state.x + gap * min(1.0, 0.03 / max(float(np.linalg.norm(gap)), 1e-9))
        target = Target(x=ref, xd=np.zeros(3), yaw_rad=yaw, q_home=HOME, tilt_rad=tilt_rad)
        sim.step(compute_torque(state, target, gains).tau)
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


def test_a_tilted_tool_rests_where_the_tilted_solve_says():
    """The reach layer of a tilted tool (tool_tilt_rad) is the controller's tilted posture."""
    goal = (0.575, 0.45, HEIGHT_M)
    model = ArmModel(base_xyz=BASE_XYZ)
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    tilted = ArmClearance(model, HOME, yaw, cabinet_boxes(*WORKSPACE, 0.75), tilt_rad=TILT_RAD)
    sim = ArmSim()
    try:
        q_sim = drive(sim, goal, 8.0, TILT_RAD)
        posture = tilted.posture(goal)
        tool_axis = model.pose(q_sim)[1][:, 2]
    finally:
        sim.close()
        model.close()
    assert posture.position_error_m < 1e-3
    np.testing.assert_allclose(posture.q, q_sim, atol=0.02)
    # the tool points down and forward, so the wrist above it leans back to the entrance
    np.testing.assert_allclose(tool_axis, [0.0, np.sin(TILT_RAD), -np.cos(TILT_RAD)], atol=0.01)


def forward_extent_m(arm: ArmClearance, q: np.ndarray, height_m: float) -> float:
    """How far the arm's body reaches ahead (+y) of the control point at one height."""
    x, _ = arm.model.pose(q)
    ahead = []
    for dx in np.linspace(-0.07, 0.07, 29):
        hit = pybullet.rayTest([x[0] + dx, x[1] + 0.3, height_m], [x[0] + dx, x[1] - 0.3,
                                                                    height_m],
                               physicsClientId=arm.model.client)[0]
        if hit[0] == arm.model.robot:
            ahead.append(hit[3][1] - x[1])
    return max(ahead)


def test_a_tilted_tool_keeps_the_wrist_above_the_control_point_within_its_radius():
    """Why tool_tilt_rad: tool down, the wrist widens above the control point, where the
    objects are touched, so an object pushed straight back must leave the target by more than
    the wrist's radius at the control point (HISTORY: 11 s2 and 12 s1 stood 7 and 8 mm short).
    """
    goal = (0.575, 0.42, HEIGHT_M)
    model = ArmModel(base_xyz=BASE_XYZ)
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    try:
        down = ArmClearance(model, HOME, yaw, [])
        q_down = down.solve(goal)
        at_cp = forward_extent_m(down, q_down, HEIGHT_M)
        above_down = [forward_extent_m(down, q_down, HEIGHT_M + dz) for dz in (0.04, 0.08)]
        tilted = ArmClearance(model, HOME, yaw, [], tilt_rad=TILT_RAD)
        q_tilt = tilted.solve(goal)
        above_tilt = [forward_extent_m(tilted, q_tilt, HEIGHT_M + dz) for dz in (0.04, 0.08)]
    finally:
        model.close()
    assert 0.050 < at_cp < 0.056                     # the wrist's radius at the control point
    assert min(above_down) > at_cp + 0.005           # tool down: 6.0 and 6.7 cm measured
    assert max(above_tilt) < at_cp + 0.002           # tilted 10 degrees: 5.3 cm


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


def test_the_body_stands_out_of_the_wrist_at_the_height_of_the_objects(arm):
    # below the wrist's lower half only the wrist is there; up to an E3 object's height the
    # links above it (lbr_iiwa_link_5 and _6) stand out further, towards +x and the entrance
    low = arm.body_shadow(MID_CABINET, 0.07)
    high = arm.body_shadow(MID_CABINET, 0.24)
    assert len(low) > 0 and np.hypot(*low.T).max() < 0.06
    assert high[:, 0].max() > 0.08 and high[:, 1].min() < -0.06
    assert set(map(tuple, np.round(low, 3))) <= set(map(tuple, np.round(high, 3)))
    assert [0.0, 0.0] in np.round(high, 3).tolist()     # the control point's own column
