"""SimBridge in-process with real PyBullet: command checks, hold, true theta, e-skin, episode."""
import numpy as np
import pybullet as pb
import pytest

from paip_sim_bridge.arm import CommandStatus, check_command
from paip_sim_bridge.bridge_core import BridgeConfig, SimBridge
from paip_sim_bridge.scenario import GeneratorConfig, Scenario, generate

LIMITS = np.full(7, 300.0)
FAR_TARGET = [[0.7, 0.5, 0.1]]


def one_object(xy, dims=(0.06, 0.06, 0.15), theta=(100.0, 20.0, 5.0), mass=1.0, fixed=False,
               targets=FAR_TARGET) -> Scenario:
    return Scenario.from_dict({'objects': [{'shape': 'box', 'xy': list(xy), 'dims': list(dims),
                                            'mass_kg': mass, 'theta': list(theta),
                                            'fixed': fixed}],
                               'targets': targets})


@pytest.fixture
def make_bridge():
    made = []

    def make(scenario, **kw):
        bridge = SimBridge(BridgeConfig(**kw), scenario)
        made.append(bridge)
        return bridge
    yield make
    for bridge in made:
        bridge.close()


def test_command_checks():
    assert check_command(np.ones(7), LIMITS).status is CommandStatus.OK
    assert check_command(np.ones(6), LIMITS).torques is None
    assert check_command(np.ones(8), LIMITS).status is CommandStatus.BAD_LENGTH
    nan = np.ones(7)
    nan[3] = np.nan
    assert check_command(nan, LIMITS).status is CommandStatus.NOT_FINITE
    assert check_command([np.inf] + [0.0] * 6, LIMITS).torques is None
    clamped = check_command([500.0, -900.0, 1, 2, 3, 4, 5], LIMITS)
    assert clamped.status is CommandStatus.CLAMPED
    np.testing.assert_allclose(clamped.torques, [300.0, -300.0, 1, 2, 3, 4, 5])


def test_rejected_command_is_never_applied_and_the_arm_holds(make_bridge):
    bridge = make_bridge(one_object([0.4, 0.5]))
    start = bridge.ee_state().position
    for _ in range(240):
        assert bridge.set_command([1e3] * 3).torques is None
        assert bridge.set_command([np.nan] * 7).torques is None
        bridge.step()
    assert bridge.holding
    assert np.linalg.norm(bridge.ee_state().position - start) < 1e-3
    assert np.all(np.abs(bridge.joint_state().effort) <= 300.0)


def test_stale_command_falls_back_to_hold(make_bridge):
    bridge = make_bridge(one_object([0.4, 0.5]), command_timeout_s=0.05)
    bridge.set_command(np.zeros(7))  # no gravity compensation: the arm starts to sag
    for _ in range(6):
        bridge.step()
    assert not bridge.holding
    for _ in range(240):
        bridge.step()
    assert bridge.holding
    held = bridge.ee_state().position
    for _ in range(240):
        bridge.step()
    assert np.linalg.norm(bridge.ee_state().position - held) < 2e-3


def push_object(bridge, force_n, steps):
    body = bridge.bodies.objects[0]
    xs = []
    for _ in range(steps):
        position, _ = pb.getBasePositionAndOrientation(body, physicsClientId=bridge.client)
        pb.applyExternalForce(body, -1, [force_n, 0.0, 0.0], position, pb.WORLD_FRAME,
                              physicsClientId=bridge.client)
        bridge.step()
        xs.append(pb.getBasePositionAndOrientation(body, physicsClientId=bridge.client)[0][0])
    return np.array(xs)


def test_spring_and_friction_give_the_drawn_theta(make_bridge):
    k, c, f = 300.0, 50.0, 5.0
    bridge = make_bridge(one_object([0.45, 0.45], theta=(k, c, f)))
    xs = push_object(bridge, 30.0, 480)
    assert xs[-1] - 0.45 == pytest.approx((30.0 - f) / k, rel=0.08)
    assert abs(xs[-1] - xs[-20]) < 1e-5  # at rest: held by the spring against friction


def test_damping_and_friction_give_the_drawn_theta(make_bridge):
    k, c, f = 1.0, 100.0, 2.0
    bridge = make_bridge(one_object([0.40, 0.45], theta=(k, c, f)))
    xs = push_object(bridge, 12.0, 120)
    velocity = (xs[-1] - xs[-11]) / (10 * bridge.dt)
    assert velocity == pytest.approx((12.0 - f) / c, rel=0.05)


def test_below_friction_nothing_moves(make_bridge):
    bridge = make_bridge(one_object([0.45, 0.45], theta=(100.0, 20.0, 8.0)))
    xs = push_object(bridge, 6.0, 240)
    assert abs(xs[-1] - 0.45) < 5e-4



@pytest.mark.parametrize('shape,dims', [('cylinder', [0.049, 0.225]), ('bottle', [0.04, 0.24]),
                                        ('box', [0.09, 0.09, 0.225])])
def test_a_push_at_arm_height_below_friction_does_not_displace(make_bridge, shape, dims):
    """An inoperable object (f above the push) must not creep when the arm pushes it 0.1 m up.

    With Bullet's default collision margins a cylinder slid 14 mm under this push (its shelf
    contacts sat inside the footprint and the tipping moment rocked it across them); without
    the upright torque the tipping moment tilted it steadily until, after ~10 s, its base lost
    grip and it slid (9 mm, the Fig. 8 water bottle). Either turned a firm, long touch of an
    inoperable object into a catastrophic displacement. The push is off-centre and lasts 12 s.
    """
    spec = {'shape': shape, 'xy': [0.53, 0.39], 'dims': dims, 'mass_kg': 0.69,
            'theta': [308.0, 22.3, 36.1], 'fixed': False}
    bridge = make_bridge(Scenario.from_dict({'objects': [spec], 'targets': FAR_TARGET}))
    body = bridge.bodies.objects[0]
    for _ in range(240 * 12):
        position, _ = pb.getBasePositionAndOrientation(body, physicsClientId=bridge.client)
        pb.applyExternalForce(body, -1, [0.0, 24.0, 0.0],
                              [position[0] + 0.01, position[1] - 0.03, 0.1],
                              pb.WORLD_FRAME, physicsClientId=bridge.client)
        bridge.step()
    position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=bridge.client)
    assert np.hypot(position[0] - 0.53, position[1] - 0.39) < 2e-3   # the limit is 1 cm
    assert np.hypot(orientation[0], orientation[1]) < 1e-3   # still upright

FRONT = (0.575, 0.19)  # box face 2.8 cm in front of the last link at home


def test_proximity_sees_an_object_in_front(make_bridge):
    empty = make_bridge(one_object([0.40, 0.50]), proximity_rays=128)
    clear = empty.proximity()
    assert clear.ranges.shape == (128,) and np.all(clear.ranges == clear.max_range_m)
    assert np.allclose(np.linalg.norm(clear.directions, axis=1), 1.0)
    assert np.allclose(clear.directions[:, 2], 0.0)
    bridge = make_bridge(one_object(FRONT), proximity_rays=128)
    for _ in range(24):
        bridge.step()
    assert bridge.episode().max_contact_force_n == 0.0  # the arm does not start in contact
    reading = bridge.proximity()
    hit = reading.ranges < reading.max_range_m
    assert 0 < hit.sum() < 64
    assert reading.ranges.min() == pytest.approx(0.028, abs=0.01)
    assert np.all(reading.directions[hit, 1] > 0.0)  # the hits look towards +y


def drive(bridge, goal, seconds, speed=0.1):
    start = bridge.ee_state().position.copy()
    goal = np.asarray(goal, dtype=float)
    for i in range(int(seconds / bridge.dt)):
        s = min(1.0, i * bridge.dt * speed / max(np.linalg.norm(goal - start), 1e-9))
        bridge.set_command(bridge.arm.impedance_torques(start + s * (goal - start)))
        bridge.step()


def test_contact_forces_when_driven_into_an_object(make_bridge):
    bridge = make_bridge(one_object(FRONT, theta=(300.0, 50.0, 15.0), mass=2.0))
    drive(bridge, [0.575, 0.20, 0.10], 1.5)
    reading = bridge.tactile()
    assert reading.unit_count == 40 and reading.unit_ids.size > 0   # 32 + 8 on the elbow
    strongest = int(np.argmax(reading.forces_n))
    assert reading.forces_n[strongest] > 2.0
    assert reading.normals[strongest, 1] < -0.7  # from the object (at +y) into the skin
    truth = bridge.ground_truth()[0]
    assert truth.displacement_m > 0.005  # the object gave way
    face_y = truth.position[1] - 0.03
    assert reading.points[strongest, 1] == pytest.approx(face_y, abs=0.01)


def test_a_model_arm_in_its_own_client_compensates_gravity(make_bridge):
    """An in-process controller's Arm lives in a fresh client, which has no gravity of its own."""
    from paip_sim_bridge.arm import HOME_JOINT_POSITIONS, Arm

    bridge = make_bridge(Scenario(targets=FAR_TARGET))
    client = pb.connect(pb.DIRECT)
    try:
        model = Arm(client)
        model.reset(HOME_JOINT_POSITIONS)
        home = np.asarray(HOME_JOINT_POSITIONS)
        np.testing.assert_allclose(model.gravity_torques(home), bridge.arm.gravity_torques(home),
                                   atol=1e-6)
        start = bridge.ee_state().position.copy()
        for _ in range(120):   # 0.5 s of the model's impedance law holding the start
            state = bridge.joint_state()
            model.set_state(state.position, state.velocity)
            bridge.set_command(model.impedance_torques(start))
            bridge.step()
        assert np.linalg.norm(bridge.ee_state().position - start) < 0.005
    finally:
        pb.disconnect(client)


def test_fixed_objects_stay_and_inoperable_pushes_are_catastrophic(make_bridge):
    fixed = make_bridge(one_object(FRONT, fixed=True))
    drive(fixed, [0.575, 0.22, 0.10], 1.2)
    assert fixed.ground_truth()[0].displacement_m < 1e-4
    assert fixed.tactile().forces_n.max() > 5.0
    heavy = make_bridge(one_object(FRONT, theta=(50.0, 20.0, 25.0), mass=2.0))
    drive(heavy, [0.575, 0.30, 0.10], 2.5)
    snap = heavy.episode()
    assert 'inoperable_pushed' in snap.events and snap.catastrophic and not snap.success


def test_reaching_the_target_is_success(make_bridge):
    bridge = make_bridge(one_object([0.40, 0.50], targets=[[0.575, 0.16, 0.10]]))
    drive(bridge, [0.575, 0.16, 0.10], 1.5)
    for _ in range(240):
        bridge.set_command(bridge.arm.impedance_torques(np.array([0.575, 0.16, 0.10])))
        bridge.step()
    snap = bridge.episode()
    assert snap.targets_reached.all() and snap.success, snap
    bridge.reset()
    assert not bridge.episode().targets_reached.any() and bridge.episode().episode == 2


@pytest.mark.parametrize('seed,fill', [(2, 0.0), (3, 0.9), (4, 0.5)])
def test_generated_objects_never_start_touching_the_arm(make_bridge, seed, fill):
    scenario = generate(GeneratorConfig(seed=seed, object_count=15, fill_ratio=fill,
                                        fixed_probability=0.3))
    bridge = make_bridge(scenario)
    for _ in range(24):
        bridge.step()
    assert bridge.episode().max_contact_force_n == 0.0
    assert max(o.displacement_m for o in bridge.ground_truth()) < 1e-3


def test_same_seed_same_object_poses(make_bridge):
    scenario = generate(GeneratorConfig(seed=11, object_count=8))
    poses = []
    for _ in range(2):
        bridge = make_bridge(scenario)
        for _ in range(120):
            bridge.step()
        poses.append(bridge.object_poses())
    for oid, (position, orientation) in poses[0].items():
        np.testing.assert_array_equal(position, poses[1][oid][0])
        np.testing.assert_array_equal(orientation, poses[1][oid][1])


def test_an_arm_push_measures_the_drawn_theta(make_bridge):
    """Skin force along the push = k dx + c v + f + m a: a least-squares fit gets theta back."""
    k, c, f, mass = 200.0, 80.0, 10.0, 2.0
    bridge = make_bridge(one_object([0.575, 0.25], theta=(k, c, f), mass=mass))
    body = bridge.bodies.objects[0]
    start = bridge.ee_state().position.copy()
    rows, previous_v = [], 0.0
    for i in range(int(3.5 / bridge.dt)):
        goal = start.copy()
        goal[1] = min(0.40, start[1] + 0.05 * i * bridge.dt)
        bridge.set_command(bridge.arm.impedance_torques(goal, force_limit_n=80.0))
        bridge.step()
        v = pb.getBaseVelocity(body, physicsClientId=bridge.client)[0][1]
        accel, previous_v = (v - previous_v) / bridge.dt, v
        reading = bridge.tactile()
        if reading.unit_ids.size and v > 0.005:
            push = -float(np.sum(reading.normals[:, 1] * reading.forces_n))
            dx = bridge.ground_truth()[0].position[1] - 0.25
            rows.append((dx, v, 1.0, push - mass * accel))
    data = np.array(rows)
    assert len(data) > 200
    fit = np.linalg.lstsq(data[:, :3], data[:, 3], rcond=None)[0]
    assert fit[0] == pytest.approx(k, rel=0.15)
    assert fit[1] == pytest.approx(c, rel=0.3)
    assert fit[2] == pytest.approx(f, rel=0.25)  # the wrist presses down a little: more friction


def test_home_keepout_covers_the_arm_at_home():
    """Generated objects keep out of HOME_KEEPOUT: it must contain the arm's real shadow."""
    from paip_sim_bridge.arm import HOME_JOINT_POSITIONS, Arm
    from paip_sim_bridge.scenario import HOME_KEEPOUT, MAX_HEIGHT_M, point_in_convex

    client = pb.connect(pb.DIRECT)
    try:
        arm = Arm(client)
        arm.reset(HOME_JOINT_POSITIONS)
        half = [0.004, 0.004, MAX_HEIGHT_M / 2.0]
        column = pb.createMultiBody(0.0, pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=half, physicsClientId=client), physicsClientId=client)
        keepout = np.asarray(HOME_KEEPOUT)
        touched = 0
        for x in np.arange(0.30, 0.85, 0.01):
            for y in np.arange(0.0, 0.40, 0.01):
                pb.resetBasePositionAndOrientation(column, [x, y, half[2]], [0, 0, 0, 1],
                                                   physicsClientId=client)
                if pb.getClosestPoints(arm.body, column, 0.0, physicsClientId=client):
                    touched += 1
                    assert point_in_convex(np.array([x, y]), keepout), (x, y)
        assert touched > 100
    finally:
        pb.disconnect(client)


def test_the_elbow_skin_feels_a_side_wall(make_bridge):
    # The posture of a catastrophic E3 episode (end effector near x = 0.43 m, mid-depth): the
    # elbow housing (lbr_iiwa_link_3) reaches the left wall. Its contact-only units report it.
    bridge = make_bridge(one_object((0.70, 0.50)))
    bridge.arm.reset([2.0, 1.65, 0.03, -1.66, 0.28, -0.18, 0.12])   # 1 cm into the wall
    q, _ = bridge.arm.joint_state()
    for _ in range(3):
        bridge.set_command(bridge.arm.hold_torques(q))
        bridge.step()
    reading = bridge.tactile()
    elbow = [i for i, name in enumerate(reading.link_names)
             if name in ('lbr_iiwa_link_3', 'lbr_iiwa_link_4')]
    assert elbow, reading.link_names
    assert np.max(reading.forces_n[elbow]) > 0.0
    assert np.all(reading.points[elbow, 0] < 0.31)   # at the left wall (x = 0.30)
