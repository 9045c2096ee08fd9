"""The body guard (paip_control.body_guard) in the controller, against a simulated cabinet."""
import numpy as np
import pybullet as p
import pytest
from control_sim import BASE_XYZ, DT_S, HOME, ArmSim
from paip_control.body_guard import BodyGuard, BodyGuardConfig
from paip_control.controller import ControllerConfig, ImpedanceController
from paip_control.impedance import ImpedanceGains, yaw_of_down_rotation
from paip_control.kinematics import ArmModel
from paip_control.reachability import ArmClearance, cabinet_boxes
from paip_control.safety import SafetyConfig

CABINET = cabinet_boxes((0.30, 0.05), (0.85, 0.60), 0.75)
ELBOW_LINK = 2          # lbr_iiwa_link_3
# From the entrance towards the left wall at mid-depth: the elbow meets the wall once the end
# effector is left of x = 0.40 (test_reachability), while the point path stays inside.
TOWARDS_LEFT_WALL = np.array([[0.575, 0.08], [0.575, 0.33], [0.36, 0.33]])
MID_CABINET = np.array([[0.575, 0.08], [0.575, 0.30], [0.50, 0.30]])
NEAR_RIGHT_WALL = np.array([[0.575, 0.08], [0.575, 0.28], [0.70, 0.28]])
# Past the reach layer's border (x 0.43 at this depth): the reference leads the arm by up to
# the force clamp, and 20 N of task force overpowers the guard's 15 N at the elbow.
PAST_THE_LEFT_BORDER = np.array([[0.575, 0.08], [0.575, 0.33], [0.31, 0.33]])
# Inside the reach layer, the elbow about 3.5 cm from the left wall at rest.
NEAR_THE_LEFT_BORDER = np.array([[0.575, 0.08], [0.575, 0.33], [0.45, 0.33]])


def test_point_jacobian_matches_finite_differences(model):
    rng = np.random.default_rng(1)
    q = HOME + rng.uniform(-0.3, 0.3, 7)
    link = 3
    model.pose(q)
    frame = p.getLinkState(model.robot, link, computeForwardKinematics=1,
                           physicsClientId=model.client)
    local = np.array([0.03, -0.02, 0.05])
    rot = np.array(p.getMatrixFromQuaternion(frame[5])).reshape(3, 3)
    point = np.asarray(frame[4]) + rot @ local

    def world(qq):
        model.pose(qq)
        state = p.getLinkState(model.robot, link, computeForwardKinematics=1,
                               physicsClientId=model.client)
        r = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.asarray(state[4]) + r @ local

    jac = model.point_jacobian(q, link, point)
    eps = 1e-3
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        np.testing.assert_allclose((world(q + dq) - world(q - dq)) / (2 * eps), jac[:, i],
                                   atol=3e-4)
    assert np.all(jac[:, link + 1:] == 0.0)   # joints beyond the link do not move it


def loop_controller(arm: ArmModel, guard: BodyGuard | None,
                    yield_m: float = ControllerConfig.body_yield_distance_m,
                    scaling: bool = ControllerConfig.body_press_scaling) -> ImpedanceController:
    """The loop's controller (its 20 N planar clamp and 25 N contact limit) on arm."""
    return ImpedanceController(arm, ControllerConfig(
        q_home=HOME, plan_timeout_s=0.0, safety=SafetyConfig(force_limit_n=25.0),
        body_yield_distance_m=yield_m, body_press_scaling=scaling,
        gains=ImpedanceGains(stiffness_n_m=np.array([300.0, 300.0, 600.0]),
                             max_planar_force_n=20.0)), guard)


def follow(path: np.ndarray, guarded: bool, seconds: float,
           yield_m: float = ControllerConfig.body_yield_distance_m,
           scaling: bool = ControllerConfig.body_press_scaling) -> dict:
    """The loop's controller (20 N planar clamp) along path in the cabinet, guard on or off.

    ``yield_m``: the controller's body_yield_distance_m (0: the task never yields);
    ``scaling``: its body_press_scaling.
    """
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    walls = sim.add_cabinet(CABINET)
    guard = None
    if guarded:
        yaw = yaw_of_down_rotation(arm.pose(HOME)[1])
        guard = BodyGuard(ArmClearance(arm, HOME, yaw, CABINET), BodyGuardConfig())
    ctl = loop_controller(arm, guard, yield_m, scaling)
    ctl.set_plan(path, 0.0)
    log = {'wall_force': {}, 'guard_force': [], 'clearance': [], 'reasons': set(),
           'yield_cycles': 0}
    try:
        for _ in range(int(seconds / DT_S)):
            result = sim.sense_and_update(ctl)
            sim.step(result.command.tau)
            for link, force in sim.touching(walls).items():
                log['wall_force'][link] = max(log['wall_force'].get(link, 0.0), force)
            log['guard_force'].append(result.body_guard_force_n)
            log['clearance'].append(result.body_clearance_m)
            log['reasons'].add(result.reason)
            log['yield_cycles'] += result.body_yield
        log['final'] = result.position
    finally:
        arm.close()
        sim.close()
    return log


def test_the_guard_keeps_the_elbow_off_the_wall_where_the_point_path_would_put_it():
    bare = follow(TOWARDS_LEFT_WALL, guarded=False, seconds=14.0)
    assert ELBOW_LINK in bare['wall_force']          # the scene is a real hazard...
    guarded = follow(TOWARDS_LEFT_WALL, guarded=True, seconds=14.0)
    assert guarded['wall_force'] == {}               # ...which the guard prevents
    assert max(guarded['guard_force']) > 1.0
    assert min(guarded['clearance']) > 0.0
    # compliant, not frozen: the end effector still went most of the way
    assert 0.36 < guarded['final'][0] < 0.42 and abs(guarded['final'][1] - 0.33) < 0.01


def test_past_the_reach_layer_the_task_yields_before_it_overpowers_the_guard():
    unyielding = follow(PAST_THE_LEFT_BORDER, guarded=True, seconds=12.0, yield_m=0.0,
                        scaling=False)
    assert ELBOW_LINK in unyielding['wall_force']    # the guard alone loses to the task...
    assert unyielding['yield_cycles'] == 0
    yielding = follow(PAST_THE_LEFT_BORDER, guarded=True, seconds=12.0, scaling=False)
    assert yielding['wall_force'] == {}              # ...which yields 1 cm from the wall
    assert min(yielding['clearance']) > 0.005
    assert any('yields to the body guard' in reason for reason in yielding['reasons'])
    assert yielding['yield_cycles'] > 0              # reported, for the episode's record


def test_the_push_fades_with_the_clearance_so_the_body_stays_out_of_the_yield():
    """The task's clamp falls across the guard's band: the held arm settles, no relay."""
    relay = follow(PAST_THE_LEFT_BORDER, guarded=True, seconds=12.0, scaling=False)
    faded = follow(PAST_THE_LEFT_BORDER, guarded=True, seconds=12.0, scaling=True)
    assert faded['wall_force'] == {}
    assert faded['yield_cycles'] == 0 < relay['yield_cycles']
    assert min(faded['clearance']) > ControllerConfig.body_yield_distance_m
    assert min(faded['clearance']) > min(relay['clearance']) + 0.001   # 12.4 against 9.8 mm
    # (the guard's largest force is the same in both: its damper braking the arrival, 29.5 N)


def test_the_guard_is_silent_in_the_middle_of_the_cabinet():
    log = follow(MID_CABINET, guarded=True, seconds=9.0)
    assert max(log['guard_force']) == 0.0 and log['wall_force'] == {}
    assert np.linalg.norm(log['final'][:2] - MID_CABINET[-1]) < 0.002


def test_a_goal_the_reach_layer_allows_is_still_reached_with_the_guard_on():
    # at rest at (0.70, 0.28) lbr_iiwa_link_4 is 3 cm from the right wall (above the reach
    # layer's 2 cm); arriving, the posture lags and swings it closer, where the guard acts
    log = follow(NEAR_RIGHT_WALL, guarded=True, seconds=10.0)
    assert log['wall_force'] == {}
    assert np.linalg.norm(log['final'][:2] - NEAR_RIGHT_WALL[-1]) < 0.002


def shove_the_elbow(guard_config: BodyGuardConfig, force_n: float, settle_s: float = 12.0,
                    shove_s: float = 0.2, after_s: float = 2.0) -> dict:
    """At rest near the left wall, the arm's point nearest it shoved towards it for shove_s.

    What a held arm's self-motion did in E3 9 s5 (2026-12-24, replayed in-process with
    scripts/replay_control_of_bag.py): the elbow from over 2 cm to the wall in 0.1 s, too fast
    for a spring that acts only within 2 cm.
    """
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    walls = sim.add_cabinet(CABINET)
    yaw = yaw_of_down_rotation(arm.pose(HOME)[1])
    guard = BodyGuard(ArmClearance(arm, HOME, yaw, CABINET), guard_config)
    ctl = loop_controller(arm, guard)
    ctl.set_plan(NEAR_THE_LEFT_BORDER, 0.0)
    log = {'wall_force': 0.0, 'clearance': [], 'rest_m': None}
    start, stop = int(settle_s / DT_S), int((settle_s + shove_s) / DT_S)
    shove = np.zeros(7)
    try:
        for i in range(stop + int(after_s / DT_S)):
            result = sim.sense_and_update(ctl)
            if i == start:
                q, _ = sim.joints()
                arm.pose(q)
                nearest = guard.clearance.closest_point(0.2)
                log['rest_m'] = nearest.distance_m
                jac = arm.point_jacobian(q, nearest.link, nearest.point)
                shove = jac.T @ (-force_n * nearest.normal)
            sim.step(result.command.tau + (shove if start <= i < stop else 0.0))
            if i >= start:
                log['clearance'].append(result.body_clearance_m)
                log['wall_force'] = max([log['wall_force'], *sim.touching(walls).values()])
    finally:
        arm.close()
        sim.close()
    return log


def test_the_guard_brakes_a_fast_approach_before_its_spring_acts():
    unbraked = shove_the_elbow(BodyGuardConfig(damping_ns_m=30.0, braking_distance_m=0.0),
                               force_n=20.0)
    assert unbraked['rest_m'] > 0.03                 # at rest outside the spring's 2 cm...
    assert unbraked['wall_force'] > 80.0             # ...a 4 N s shove hits the wall (366 N)
    braked = shove_the_elbow(BodyGuardConfig(), force_n=20.0)
    assert braked['rest_m'] > 0.03
    assert braked['wall_force'] == 0.0               # the damper from 5 cm in stops it
    assert min(braked['clearance']) > 0.0


def test_the_guard_stops_a_held_arms_snap():
    """A shove the old guard (100 N s/m, 15 N) let through, the one E3 14 s31's elbow met."""
    old = BodyGuardConfig(damping_ns_m=100.0, max_force_n=15.0, damping_rate_limit_1_s=0.0)
    for force_n, shove_s in ((20.0, 0.5), (30.0, 0.3)):
        before = shove_the_elbow(old, force_n=force_n, shove_s=shove_s)
        assert before['wall_force'] > 80.0           # the damage limit (232 and 352 N)
        now = shove_the_elbow(BodyGuardConfig(), force_n=force_n, shove_s=shove_s)
        assert now['wall_force'] == 0.0              # 16 and 17 mm short of the wall
        assert min(now['clearance']) > 0.005


def test_the_damper_is_capped_by_the_effective_mass_of_the_point(model):
    """By the back panel the wrist (lbr_iiwa_link_6) is nearest and moves like 2.9 kg along
    the normal: its damper is capped at 72 1/s x that, about 210 N s/m; at the elbow (6.4 kg)
    the cap lies above damping_ns_m."""
    yaw = yaw_of_down_rotation(model.pose(HOME)[1])
    clearance = ArmClearance(model, HOME, yaw, CABINET)
    config = BodyGuardConfig()
    guard = BodyGuard(clearance, config)
    for goal, capped in (((0.575, 0.50, 0.10), True), ((0.45, 0.33, 0.10), False)):
        q = clearance.posture(goal).q
        model.pose(q)
        nearest = clearance.closest_point(0.05)
        assert 0.02 < nearest.distance_m < 0.05           # the damper's band, not the spring's
        jac = model.point_jacobian(q, nearest.link, nearest.point)
        qd = np.linalg.pinv(jac) @ (-0.02 * nearest.normal)   # towards the wall at 2 cm/s
        push = jac.T @ nearest.normal
        m_eff = 1.0 / float(push @ np.linalg.solve(model.mass_matrix(q), push))
        damper_ns_m = guard.repulsion(q, qd).force_n / 0.02
        if capped:
            assert damper_ns_m == pytest.approx(config.damping_rate_limit_1_s * m_eff, rel=0.01)
            assert damper_ns_m < 0.6 * config.damping_ns_m
        else:
            assert damper_ns_m == pytest.approx(config.damping_ns_m, rel=0.01)


def test_the_arm_settles_by_the_back_panel_with_the_capped_damper():
    """The end effector brought near the back panel, the wrist within the damper's 5 cm: the
    arm still settles on the goal (no ringing from the damper)."""
    log = follow(np.array([[0.575, 0.08], [0.575, 0.50]]), guarded=True, seconds=14.0)
    assert log['wall_force'] == {}
    assert np.linalg.norm(log['final'][:2] - [0.575, 0.50]) < 0.002
    assert max(log['guard_force'][-240:]) < 0.5           # quiet once settled


def test_a_guard_on_another_model_is_refused(model):
    other = ArmModel(base_xyz=BASE_XYZ)
    try:
        yaw = yaw_of_down_rotation(other.pose(HOME)[1])
        guard = BodyGuard(ArmClearance(other, HOME, yaw, CABINET), BodyGuardConfig())
        with pytest.raises(ValueError, match='own arm model'):
            ImpedanceController(model, ControllerConfig(q_home=HOME), guard)
    finally:
        other.close()
