"""The control core against real PyBullet: kinematics, path following, safety, the whole law."""
import numpy as np
import pybullet as p
import pytest
from control_sim import BASE_XYZ, HOME, ArmSim
from paip_control.controller import ControllerConfig, ImpedanceController, order_joint_state
from paip_control.impedance import (
    ImpedanceGains,
    down_rotation,
    rotation_error,
    tool_tilt_of,
    yaw_of_down_rotation,
)
from paip_control.kinematics import ArmModel
from paip_control.path_follower import PathFollower, project_onto_polyline
from paip_control.safety import (
    NO_CONTACT, Contact, ContactSupervisor, SafetyConfig, strongest_contact,
)

DT = 1.0 / 240.0
L_PATH = np.array([[0.575, 0.08], [0.575, 0.28], [0.70, 0.28]])


def test_home_pose_matches_the_bridge_facts(model):
    x, rot = model.pose(HOME)
    np.testing.assert_allclose(x, [0.575, 0.08, 0.10], atol=2e-4)
    assert rot[:, 2] @ np.array([0.0, 0.0, -1.0]) > 0.9999   # tool pointing down


def test_jacobian_matches_finite_differences_of_forward_kinematics(model):
    rng = np.random.default_rng(0)
    q = HOME + rng.uniform(-0.3, 0.3, 7)
    jac = model.jacobian(q)
    eps = 1e-3   # central differences; PyBullet's link poses carry float32 rounding
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        x1, r1 = model.pose(q + dq)
        x0, r0 = model.pose(q - dq)
        np.testing.assert_allclose((x1 - x0) / (2 * eps), jac[:3, i], atol=3e-4)
        np.testing.assert_allclose(rotation_error(r1, r0) / (2 * eps), jac[3:, i], atol=3e-4)


def test_gravity_compensation_holds_the_arm_still():
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    try:
        for _ in range(240):
            q, qd = sim.joints()
            sim.step(arm.inverse_dynamics(q, qd))
        q, _ = sim.joints()
        np.testing.assert_allclose(q, HOME, atol=2e-3)
    finally:
        arm.close()
        sim.close()


def test_rotation_error_is_axis_times_angle():
    r = down_rotation(0.3)
    np.testing.assert_allclose(rotation_error(down_rotation(0.5), r), [0, 0, 0.2], atol=1e-12)
    assert yaw_of_down_rotation(r) == pytest.approx(0.3)


def test_follower_moves_at_speed_and_stops_exactly_at_the_end():
    f = PathFollower(0.05, 0.25)
    f.anchor(L_PATH[0])
    f.set_plan(L_PATH)
    speeds, positions = [], []
    for _ in range(int(12.0 / DT)):
        ref = f.step(DT)
        speeds.append(np.linalg.norm(ref.velocity))
        positions.append(ref.position)
    assert max(speeds) == pytest.approx(0.05, abs=1e-9)
    assert ref.at_end and np.allclose(ref.position, L_PATH[-1])
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert steps.max() <= 0.05 * DT + 1e-9          # never faster than the speed: no jump
    corner = np.argmin(np.linalg.norm(np.asarray(positions) - L_PATH[1], axis=1))
    assert speeds[corner] < 0.01                      # the right angle is taken slowly


def test_new_plan_continues_from_the_projection_without_a_jump():
    f = PathFollower(0.05, 0.25)
    f.anchor(L_PATH[0])
    f.set_plan(L_PATH)
    for _ in range(240):
        before = f.step(DT).position
    # The planner's next plan starts where the arm is (behind the reference) and bends away.
    new = np.array([[0.575, 0.12], [0.575, 0.20], [0.45, 0.30]])
    f.set_plan(new)
    after = f.step(DT)
    assert np.linalg.norm(after.position - before) <= 0.05 * DT + 1e-9
    _, on_new, _ = project_onto_polyline(new, after.position)
    assert np.linalg.norm(on_new - after.position) < 1e-3
    for _ in range(int(10.0 / DT)):
        ref = f.step(DT)
    assert np.allclose(ref.position, new[-1])


def test_empty_plan_and_stale_plan_hold():
    f = PathFollower(0.05, 0.25)
    f.anchor(L_PATH[0])
    f.set_plan(L_PATH)
    for _ in range(120):
        f.step(DT)
    for _ in range(60):                           # stale: comes smoothly to rest
        held = f.step(DT, advance=False)
    assert np.linalg.norm(held.velocity) == 0.0
    f.set_plan(np.zeros((0, 2)))
    ref = f.step(DT)
    assert not ref.has_plan and np.allclose(ref.position, held.position)


def test_supervisor_slows_then_backs_off_along_the_normal_with_hysteresis():
    sup = ContactSupervisor(SafetyConfig(force_limit_n=10.0))
    assert sup.step(Contact(1.0, np.zeros(3)), DT).speed_scale == 1.0
    assert 0.0 < sup.step(Contact(6.0, np.array([-1.0, 0, 0])), DT).speed_scale < 1.0
    action = sup.step(Contact(8.5, np.array([-1.0, 0, 0])), DT)
    assert action.backing_off and action.displacement[0] < 0.0
    assert sup.step(Contact(1.0, np.array([-1.0, 0, 0])), DT).backing_off   # not far enough
    for _ in range(int(0.3 / DT)):
        action = sup.step(Contact(1.0, np.array([-1.0, 0, 0])), DT)
    assert not action.backing_off
    assert sup.step(Contact(9.0, np.array([0.0, 0, 1.0])), DT).retreat_m > 0.0


def test_bad_inputs_are_refused():
    names = [f'lbr_iiwa_joint_{i}' for i in range(1, 8)]
    assert isinstance(order_joint_state(names, [0.0] * 6, [0.0] * 6, names), str)
    assert isinstance(order_joint_state(names, [np.nan] + [0.0] * 6, [0.0] * 7, names), str)
    assert isinstance(order_joint_state(names[:6], [0.0] * 6, [0.0] * 6, names), str)
    q, _, index = order_joint_state(names[::-1], list(range(7)), [0.0] * 7, names)
    assert index == list(range(6, -1, -1)) and q[0] == 6.0
    assert strongest_contact([1.0, np.nan, 3.0], [(1, 0, 0), (0, 1, 0), (0, 0, 1)]).force_n == 3


def run_closed_loop(boxes=(), seconds=12.0, path=L_PATH, force_limit_n=15.0, delay_steps=0,
                    **config):
    """The controller on our own PyBullet arm; each command applied delay_steps steps late."""
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    bodies = [sim.add_box(*b) for b in boxes]
    ctl = ImpedanceController(arm, ControllerConfig(
        q_home=HOME, plan_timeout_s=0.0, safety=SafetyConfig(force_limit_n=force_limit_n),
        **config))
    ctl.set_plan(path, 0.0)
    log = {'err': [], 'force': [], 'cross': [], 'state': [], 'speed': []}
    pending = [np.zeros(7)] * delay_steps
    try:
        for _ in range(int(seconds / DT)):
            qd = sim.joints()[1]
            result = sim.sense_and_update(ctl)
            pending.append(result.command.tau)
            sim.step(pending.pop(0) if delay_steps else result.command.tau)
            log['speed'].append(float(np.max(np.abs(qd))))
            log['err'].append(result.tracking_error_m)
            log['force'].append(sim.contact()[0])
            log['state'].append(result.state.value)
            _, on_path, _ = project_onto_polyline(path, result.position[:2])
            log['cross'].append(np.linalg.norm(on_path - result.position[:2]))
        log['final'] = result.position
        log['bodies'] = [sim.body_xy(b) for b in bodies]
    finally:
        arm.close()
        sim.close()
    return log


def test_l_path_is_tracked_within_5_mm_rms_and_ends_on_the_goal():
    log = run_closed_loop()
    assert np.sqrt(np.mean(np.square(log['err']))) < 0.005
    assert np.sqrt(np.mean(np.square(log['cross']))) < 0.005
    assert np.linalg.norm(log['final'][:2] - L_PATH[-1]) < 0.002
    assert abs(log['final'][2] - 0.10) < 0.003
    assert log['state'][-1] == 'HOLD'


def test_default_gains_tolerate_commands_arriving_three_steps_late():
    # A paced bridge applies what arrives when it arrives; the velocity feedback must not
    # turn unstable when the answer to state k lands at step k + 3 (12.5 ms).
    log = run_closed_loop(delay_steps=3)
    assert max(log['speed']) < 1.0
    assert np.sqrt(np.mean(np.square(log['err']))) < 0.005


def test_light_box_is_pushed_and_fixed_box_stays_under_the_force_limit():
    path = np.array([[0.575, 0.08], [0.575, 0.28], [0.80, 0.28]])
    light = run_closed_loop([((0.70, 0.28), (0.03, 0.03, 0.08), 0.2)], 14.0, path)
    assert light['bodies'][0][0] > 0.75              # pushed along +x by more than 5 cm
    assert max(light['force']) < 15.0
    fixed = run_closed_loop([((0.70, 0.28), (0.03, 0.03, 0.08), 0.0)], 10.0, path)
    assert max(fixed['force']) > 3.0                 # it did push
    assert max(fixed['force']) < 15.0
    assert 'BACKOFF' in fixed['state'] or 'HOLD' in fixed['state']


def test_an_arm_held_short_of_the_plan_end_is_pressed_on_up_to_the_lead_limit(model):
    # The arm is held 1.5 cm short of the plan's end (an object against the wrist): the
    # reference must move past the goal until the spring reaches the clamped push, and be
    # the goal again once the arm gets there.
    ctl = ImpedanceController(model, ControllerConfig(q_home=HOME, tactile_timeout_s=0.0,
                                                      plan_timeout_s=0.0))
    home_xy = model.pose(HOME)[0][:2]
    goal = home_xy + np.array([0.0, 0.015])
    ctl.set_plan(np.array([home_xy, goal]), 0.0)
    still = np.zeros(7)
    references = []
    for i in range(int(6.0 / DT)):
        result = ctl.update(HOME, still, i * DT)
        references.append(result.reference[:2].copy())
    lead = np.linalg.norm(references[-1] - home_xy)
    assert lead == pytest.approx(ctl.lead_limit_m, abs=1e-6)   # clamp force / stiffness
    assert references[-1][1] > goal[1] + 0.005                 # past the goal, along the error
    assert 'pressing on' in result.reason
    ahead = [r[1] - goal[1] for r in references]
    assert np.all(np.diff(ahead) >= -1e-12)                    # it grows, never jumps back
    # the arm gets there (the object gave way): the reference is the goal again
    q = HOME.copy()
    for _ in range(5):   # Gauss-Newton on the planar position
        q = q + np.linalg.pinv(model.jacobian(q)[:2]) @ (goal - model.pose(q)[0][:2])
    assert np.linalg.norm(model.pose(q)[0][:2] - goal) < 1e-4
    result = ctl.update(q, still, 6.0 + DT)
    np.testing.assert_allclose(result.reference[:2], goal, atol=1e-9)
    assert 'pressing' not in result.reason


def test_the_press_past_the_goal_stops_at_its_own_limit(model):
    # With a 20 N clamp the lead limit is 5 cm; past the goal (off the plan, where the planner
    # has not checked the arm's reach) the reference goes no further than end_press_limit_m.
    gains = ImpedanceGains(max_planar_force_n=20.0)
    ctl = ImpedanceController(model, ControllerConfig(q_home=HOME, tactile_timeout_s=0.0,
                                                      plan_timeout_s=0.0, gains=gains,
                                                      end_press_limit_m=0.015))
    home_xy = model.pose(HOME)[0][:2]
    goal = home_xy + np.array([0.0, 0.01])
    ctl.set_plan(np.array([home_xy, goal]), 0.0)
    for i in range(int(6.0 / DT)):
        result = ctl.update(HOME, np.zeros(7), i * DT)
    assert ctl.lead_limit_m == pytest.approx(0.05)
    assert result.reference[1] - goal[1] == pytest.approx(0.015, abs=1e-9)
    assert 'pressing on (15 mm past it)' in result.reason


def hold_home(gains, seconds=1.0):
    """Run the law holding home; return the largest joint speed seen."""
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    ctl = ImpedanceController(arm, ControllerConfig(q_home=HOME, gains=gains,
                                                    tactile_timeout_s=0.0,
                                                    runaway_speed_rad_s=1e9))
    peak, scale = 0.0, 1.0
    try:
        for _ in range(int(seconds / DT)):
            q, qd = sim.joints()
            result = ctl.update(q, qd, sim.time_s)
            scale = min(scale, result.command.damping_scale)
            sim.step(result.command.tau)
            peak = max(peak, float(np.max(np.abs(qd))))
    finally:
        arm.close()
        sim.close()
    return peak, scale


def test_damping_guard_keeps_an_over_damped_law_stable_at_240_hz():
    # 2 N m s/rad of yaw damping acts on joint 7 alone, whose inertia allows about 0.29.
    over = dict(rot_damping_nms_rad=np.array([1.0, 1.0, 2.0]))
    unguarded, _ = hold_home(ImpedanceGains(**over, damping_dt_limit=1e9))
    guarded, scale = hold_home(ImpedanceGains(**over))
    assert unguarded > 5.0                   # explicit damping beyond 2 M / dt diverges
    assert guarded < 0.01 and scale < 1.0    # scaled down, the arm stays at rest


def settle_self_motion(gains, kick_rad_s=1.0, seconds=3.0, delay_steps=1):
    """Start the arm at home swinging its elbow (the null space of J) at kick_rad_s; hold it.

    Returns the joint speed envelope per cycle (rad/s) and the tool's largest drift (m).
    """
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    ctl = ImpedanceController(arm, ControllerConfig(q_home=HOME, gains=gains,
                                                    tactile_timeout_s=0.0,
                                                    runaway_speed_rad_s=1e9))
    self_motion = np.linalg.svd(arm.state(HOME, np.zeros(7)).jac)[2][-1]
    self_motion *= kick_rad_s / np.max(np.abs(self_motion))
    speeds, drift = [], 0.0
    try:
        start = arm.pose(HOME)[0]
        for j in range(7):
            p.resetJointState(sim.robot, j, float(HOME[j]), float(self_motion[j]),
                              physicsClientId=sim.client)
        pending = [np.zeros(7)] * delay_steps
        for _ in range(int(seconds / DT)):
            q, qd = sim.joints()
            result = ctl.update(q, qd, sim.time_s)
            pending.append(result.command.tau)
            sim.step(pending.pop(0))
            speeds.append(float(np.max(np.abs(qd))))
            drift = max(drift, float(np.linalg.norm(result.position - start)))
    finally:
        arm.close()
        sim.close()
    return np.array(speeds), drift


def test_a_swinging_elbow_settles_within_a_second_without_moving_the_tool():
    # The null-space damping acts on M qd: the elbow's self-motion, heavy shoulder and light
    # wrist together, decays at its rate. A joint damping of 0.5 N m s/rad (the most the
    # wrist allowed) left it swinging at 0.1 rad/s after 5 s.
    speeds, drift = settle_self_motion(ImpedanceGains())
    assert speeds[:10].max() > 0.9                       # it did swing
    assert speeds[int(1.0 / DT):].max() < 0.05          # and settled within 1 s
    assert drift < 0.005                                 # the tool held its place
    weak, _ = settle_self_motion(ImpedanceGains(nullspace_damping_rate_1_s=0.5))
    assert weak[int(1.0 / DT):].max() > 0.3              # the test can tell a weak damping


def test_a_teleported_arm_restarts_the_controller_at_its_new_pose():
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    ctl = ImpedanceController(arm, ControllerConfig(q_home=HOME, tactile_timeout_s=0.0,
                                                    plan_timeout_s=0.0))
    try:
        ctl.set_plan(L_PATH, 0.0)
        for _ in range(240):
            q, qd = sim.joints()
            sim.step(ctl.update(q, qd, sim.time_s).command.tau)
        assert ctl.update(*sim.joints(), sim.time_s + DT).state.value == 'TRACK'
        moved = HOME + np.array([0.2, 0, 0, 0, 0, 0, 0])
        result = ctl.update(moved, np.zeros(7), sim.time_s + 2 * DT)
        x, _ = arm.pose(moved)
        assert result.state.value == 'HOLD' and result.reason == 'no plan'
        np.testing.assert_allclose(result.reference[:2], x[:2], atol=1e-9)
    finally:
        arm.close()
        sim.close()


def test_a_runaway_arm_is_not_commanded_until_it_is_slow_again():
    arm = ArmModel(base_xyz=BASE_XYZ)
    try:
        ctl = ImpedanceController(arm, ControllerConfig(q_home=HOME, tactile_timeout_s=0.0,
                                                        plan_timeout_s=0.0))
        ctl.set_plan(L_PATH, 0.0)
        assert ctl.update(HOME, np.zeros(7), 0.0).command is not None
        fast = np.zeros(7)
        fast[6] = 5.0
        result = ctl.update(HOME, fast, DT)
        assert result.command is None and result.state.value == 'STOPPED'
        assert ctl.update(HOME, fast * 0.1, 2 * DT).command is None     # 0.5 rad/s: not yet
        result = ctl.update(HOME, np.zeros(7), 3 * DT)
        assert result.command is not None and result.state.value == 'TRACK'   # plan rejoined
    finally:
        arm.close()


def tilt_from_home(rate_rad_s: float, seconds: float = 2.0, trigger: str = 'always',
                   contacts: tuple[Contact | None, ...] = (None,)
                   ) -> tuple[float, float, list[str]]:
    """The arm started tool down with tool_tilt_rad 10 degrees: (final tilt, peak joint speed,
    the states of the cycles). With ``contacts``, each one is felt for ``seconds`` in turn
    (None: no contact) and the tilt is the arm's at the end of each (a list)."""
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    ctl = ImpedanceController(arm, ControllerConfig(
        q_home=HOME, tactile_timeout_s=0.0, plan_timeout_s=0.0, tool_tilt_rad=np.radians(10.0),
        tool_tilt_rate_rad_s=rate_rad_s, tool_tilt_trigger=trigger))
    peak, states, tilts = 0.0, [], []
    try:
        for contact in contacts:
            for _ in range(int(seconds / DT)):
                q, qd = sim.joints()
                peak = max(peak, float(np.max(np.abs(qd))))
                ctl.set_contact(contact or NO_CONTACT, sim.time_s)
                result = ctl.update(q, qd, sim.time_s)
                states.append(result.state.value)
                sim.step(np.zeros(7) if result.command is None else result.command.tau)
            tilts.append(tool_tilt_of(arm.pose(sim.joints()[0])[1]))
    finally:
        arm.close()
        sim.close()
    return (tilts[0] if len(tilts) == 1 else tilts), peak, states


def test_the_tool_tilts_from_the_start_pose_without_a_runaway_stop():
    """The commanded tilt moves at tool_tilt_rate_rad_s from the arm's own (tool down at the
    start): a step to 10 degrees turns the wrist past the runaway bound, the slewed one not."""
    tilt, peak, states = tilt_from_home(0.2)
    assert abs(tilt - np.radians(10.0)) < 0.01
    assert peak < 1.0 and 'STOPPED' not in states
    _, peak_step, states_step = tilt_from_home(1e3)
    assert peak_step > 2.0 and 'STOPPED' in states_step


def test_with_contact_ahead_the_tool_tilts_after_a_touch_ahead_and_is_down_after_one_behind():
    """tool_tilt_trigger contact_ahead: down without contact, tilted once an object is felt
    ahead of the wrist (the skin's normal along -y), down again once one is felt behind it;
    a contact from the side changes nothing."""
    ahead = Contact(5.0, np.array([0.0, -1.0, 0.0]))
    side = Contact(5.0, np.array([1.0, 0.0, 0.0]))
    behind = Contact(5.0, np.array([0.0, 0.8, 0.6]))
    tilts, peak, states = tilt_from_home(
        0.2, seconds=1.5, trigger='contact_ahead',
        contacts=(None, ahead, None, side, behind, side))
    np.testing.assert_allclose(tilts, np.radians([0, 10, 10, 10, 0, 0]), atol=0.01)
    assert peak < 1.0 and 'STOPPED' not in states


def tilt_after_pressing(contact: Contact | None, held: bool, seconds: float = 1.5,
                        slide_m_s: float = 0.0) -> tuple[float, bool]:
    """held_ahead: the arm's tilt, and whether the trigger holds it tilted (tool_tilted),
    once it has pressed towards a plan end 1 cm ahead for
    ``seconds`` (held: the joints read still, as against a jammed object; else the simulated
    arm moves freely) with ``contact`` felt, and then moved freely for 2 s without contact.
    The reference reaches the plan's end after about 0.3 s, and the press begins there.
    ``slide_m_s``: held, the joints' speeds read the control point sliding to and fro along
    x (across the way to the plan's end) at this speed, 4 mm each way."""
    sim = ArmSim()
    arm = ArmModel(base_xyz=BASE_XYZ)
    slide_qd = np.linalg.pinv(arm.jacobian(HOME)[:3]) @ np.array([slide_m_s, 0.0, 0.0])
    turn_s = 0.004 / slide_m_s if slide_m_s > 0.0 else np.inf
    ctl = ImpedanceController(arm, ControllerConfig(
        q_home=HOME, tactile_timeout_s=0.0, plan_timeout_s=0.0, tool_tilt_rad=np.radians(10.0),
        tool_tilt_trigger='held_ahead', tool_tilt_held_s=1.0))
    start = arm.pose(HOME)[0][:2]
    ctl.set_plan(np.array([start, start + [0.0, 0.01]]), 0.0)
    t_s = 0.0
    try:
        for phase_contact, phase_s, still in ((contact, seconds, held), (None, 2.0, False)):
            for _ in range(int(phase_s / DT)):
                q, qd = sim.joints()
                ctl.set_contact(phase_contact or NO_CONTACT, t_s)
                sliding = slide_qd * (1.0 if (t_s // turn_s) % 2 == 0 else -1.0)
                result = ctl.update(q, sliding if still else qd, t_s)
                if not still:
                    sim.step(np.zeros(7) if result.command is None else result.command.tau)
                t_s += DT
        tilt_rad = tool_tilt_of(arm.pose(sim.joints()[0])[1])
        assert abs(ctl.commanded_tilt_rad - tilt_rad) < 0.01   # the arm follows the command
        return tilt_rad, ctl.tool_tilted
    finally:
        arm.close()
        sim.close()


def test_with_held_ahead_the_tool_tilts_only_once_held_pressing_on_an_object_ahead():
    """tool_tilt_trigger held_ahead: the tilt is for the jam just short of a target, so a
    touch ahead while the arm moves, or a hold without contact, leaves the tool down; held
    1 s pressing on past the plan's end with an object ahead tilts it, and it stays tilted."""
    ahead = Contact(5.0, np.array([0.0, -1.0, 0.0]))
    tilt_rad, tilted = tilt_after_pressing(ahead, held=True)
    assert tilted and abs(tilt_rad - np.radians(10.0)) < 0.01
    # sliding along the jammed face is no progress to the plan's end (the bag of E3 14 s5)
    tilt_rad, tilted = tilt_after_pressing(ahead, held=True, slide_m_s=0.009)
    assert tilted and abs(tilt_rad - np.radians(10.0)) < 0.01
    for tilt_rad, tilted in (tilt_after_pressing(ahead, held=True, seconds=1.0),  # not yet 1 s
                             tilt_after_pressing(None, held=True),
                             tilt_after_pressing(ahead, held=False)):
        assert not tilted and abs(tilt_rad) < 0.01
