"""interactive_planner as an installed executable on a real ROS graph, on sim time."""
import itertools

import numpy as np
import pytest
from geometry_msgs.msg import Point32, PointStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from paip_msgs.msg import InteractionObject, MotionIntent, ObjectArray, PlannerStats
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from paip_bringup.ros_messages import occupancy_grid_msg, stamp_seconds
from paip_bringup.testing import (NODE_START_TIMEOUT_S, odom_at,
                                  stream_ee_and_send_goal)
from paip_planner import grid_geometry as gg

pytestmark = pytest.mark.integration
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
ORIGIN = np.array([0.30, 0.05])
RES = 0.0055
N = 100
# The node subscribes after its start-up, which solves the arm reach layer (1.5 s alone; over
# 20 s in a CI run beside a two-worker experiment): a wait, so generous costs nothing
# (NODE_START_TIMEOUT_S).
START_XY = ORIGIN + np.array([10.5, 50.5]) * RES
GOAL_XY = ORIGIN + np.array([90.5, 50.5]) * RES
# Tests of the planning logic on synthetic maps use the whole grid: the arm's reach layer (which
# forbids half of it near the walls) is off there and tested on its own below.
SYNTHETIC = {'arm_reach_layer': False}


def cost_map_msg(values: np.ndarray) -> OccupancyGrid:
    """The test grid (cost 0 to 100) on the test geometry."""
    return occupancy_grid_msg(np.asarray(values, dtype=np.int8), ORIGIN, RES)


def path_cells(msg: Path) -> np.ndarray:
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])
    return (xy - ORIGIN) / RES


def box_object(oid: int, state: int, centre_xy, half_m: float = 0.01) -> InteractionObject:
    o = InteractionObject(id=oid, state=state, operable=True, trace=5.0)
    o.centroid.x, o.centroid.y = float(centre_xy[0]), float(centre_xy[1])
    for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        o.footprint.points.append(Point32(x=float(centre_xy[0] + dx * half_m),
                                          y=float(centre_xy[1] + dy * half_m), z=0.0))
    return o


def test_node_plans_replans_on_map_change_and_switches_intent(ros_graph):
    sim_ns = itertools.count(5_000_000, 5_000_000)   # 5 ms of sim time per 5 ms wall tick

    def clock() -> Clock:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(next(sim_ns), 1_000_000_000)
        return msg
    ros_graph.stream(ros_graph.publisher(Clock, '/clock', 10), clock, period_s=0.005)

    plans = ros_graph.subscribe(Path, '/paip/plan')
    stats = ros_graph.subscribe(PlannerStats, '/paip/planner/stats')
    intents = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    goal_pub = ros_graph.publisher(PointStamped, '/paip/goal')
    objects_pub = ros_graph.publisher(ObjectArray, '/paip/objects', LATCHED)
    ros_graph.start_executable('paip_planner', 'interactive_planner',
                               params={'use_sim_time': True, **SYNTHETIC})
    for topic in ('/paip/cost_map', '/paip/ee_odom', '/paip/goal', '/clock'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)

    free = np.zeros((N, N))
    map_pub.publish(cost_map_msg(free))
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents, START_XY, GOAL_XY)

    # a valid path within a second (3 s allowed for this shared, noisy 2-core machine)
    first = plans.wait_for(1, timeout=3.0, predicate=lambda m: len(m.poses) >= 2)[-1]
    cells = path_cells(first)
    assert gg.path_is_clear(free, cells)
    assert np.allclose(cells[0], [10.5, 50.5], atol=1e-6)
    assert np.allclose(cells[-1], [90.5, 50.5], atol=1e-6)
    assert first.header.frame_id == 'world' and first.poses[0].pose.position.z == 0.10
    # a straight line on an empty map: the simplifier's work, done in full even when the search
    # ran past the cycle's cap (CI beside a two-worker experiment); the first plan may come from
    # a map or odometry the node had only in part, so the straight line may follow it
    plans.wait_for(1, timeout=10.0, predicate=lambda m: len(path_cells(m)) == 2)

    # a wall across the straight line, with a gap at the top: the path must change and avoid it
    walled = np.zeros((N, N), dtype=np.int16)
    walled[10:100, 50] = 100
    map_pub.publish(cost_map_msg(walled))
    grid = walled / 100.0

    def detours(msg: Path) -> bool:
        c = path_cells(msg)
        return len(c) > 2 and gg.path_is_clear(grid, c)
    plans.wait_for(1, timeout=5.0, predicate=detours)

    # the rate is counted on the /clock we publish and never exceeds replan_rate_hz (50) there;
    # how close to 50 it gets is a benchmark's business (paip bench-planner-node), not a test's
    rate = stats.wait_for(1, timeout=60.0, predicate=lambda m: m.replans > 60)[-1].replan_rate_hz
    assert 5.0 <= rate <= 55.0
    # replans keep succeeding exactly (one may miss its budget on a loaded machine)
    stats.wait_for(5, timeout=60.0, predicate=lambda m: m.exact and m.replans > 60)

    # an unmodelled object on the current path: intent PERCEPTION, target its centre
    on_path = 0.5 * (ORIGIN + path_cells(plans.latest)[1] * RES) + 0.5 * START_XY
    pool = ObjectArray()
    pool.objects = [box_object(7, InteractionObject.UNMODELLED, on_path)]
    objects_pub.publish(pool)
    seen = intents.wait_for(1, timeout=5.0,
                            predicate=lambda m: m.mode == MotionIntent.PERCEPTION)[-1]
    assert seen.object_id == 7
    assert np.allclose([seen.target.x, seen.target.y], on_path, atol=1e-9)
    # modelled: back to the task target
    pool.objects[0].state, pool.objects[0].trace = InteractionObject.MODELLED, 0.01
    objects_pub.publish(pool)
    back = intents.wait_for(1, timeout=5.0, predicate=lambda m: m.mode == MotionIntent.MOTION
                            and m.header.stamp.sec * 1e9 + m.header.stamp.nanosec
                            > seen.header.stamp.sec * 1e9 + seen.header.stamp.nanosec)[-1]
    assert np.allclose([back.target.x, back.target.y], GOAL_XY, atol=1e-9)


def test_reach_action_succeeds_aborts_unreachable_and_refuses_bad_maps(ros_graph):
    from rclpy.action import ActionClient

    from paip_msgs.action import Reach
    plans = ros_graph.subscribe(Path, '/paip/plan')
    intents = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    node = ros_graph.start_executable('paip_planner', 'interactive_planner',
                                      params={'use_sim_time': False, **SYNTHETIC})
    ros_graph.wait_for_subscribers('/paip/cost_map', timeout=NODE_START_TIMEOUT_S)
    ros_graph.wait_for_subscribers('/paip/ee_odom', timeout=NODE_START_TIMEOUT_S)
    grid = np.zeros((N, N), dtype=np.int16)
    grid[40:60, 70:90] = 100           # an inoperable object around cell (80, 50)
    map_pub.publish(cost_map_msg(grid))
    ee = {'xy': START_XY}                # where the streamed end effector is
    ros_graph.stream(odom_pub, lambda: odom_at(ee['xy']))
    client = ActionClient(ros_graph.node, Reach, '/paip/reach')
    ros_graph.wait_until(lambda: client.server_is_ready(), 20.0, 'the /paip/reach server')

    feedback = []

    def send(target_xy, want_handle=False):
        goal = Reach.Goal()
        goal.target.header.frame_id = 'world'
        goal.target.point.x, goal.target.point.y = float(target_xy[0]), float(target_xy[1])
        goal.tolerance_m = 0.005
        future = client.send_goal_async(goal, feedback_callback=feedback.append)
        ros_graph.wait_until(future.done, 10.0, 'goal acceptance')
        handle = future.result()
        assert handle.accepted
        result = handle.get_result_async()
        return (handle, result) if want_handle else result

    # a goal inside the inoperable object: aborted as unreachable, not left spinning
    inside = ORIGIN + np.array([80.5, 50.5]) * RES
    result = send(inside)
    # (first it approaches for unreachable_confirm_s = 3 s: the map may still change)
    assert intents.wait_for(1, timeout=10.0, predicate=lambda m: m.mode == MotionIntent.MOTION
                            and 'approaching' in m.reason)
    ros_graph.wait_until(result.done, 30.0, 'the unreachable goal to end')
    assert not result.result().result.success
    assert 'unreachable' in result.result().result.reason
    assert intents.wait_for(1, timeout=5.0,
                            predicate=lambda m: m.mode == MotionIntent.UNREACHABLE)

    # a reachable goal with feedback, then canceled
    far = ORIGIN + np.array([60.5, 90.5]) * RES
    feedback.clear()
    handle, result = send(far, want_handle=True)
    expected = np.linalg.norm(far - START_XY)
    ros_graph.wait_until(lambda: any(abs(f.feedback.distance_m - expected) < 1e-6
                                     for f in feedback), 10.0, 'Reach feedback')
    # the first feedback may still carry the previous goal's UNREACHABLE until the next replan
    ros_graph.wait_until(lambda: any(f.feedback.mode == MotionIntent.MOTION for f in feedback),
                         10.0, 'Reach feedback in MOTION mode')
    handle.cancel_goal_async()
    ros_graph.wait_until(result.done, 10.0, 'the canceled goal to end')
    assert result.result().result.reason == 'canceled'

    # a reachable goal: plans arrive; moving the end effector there ends it with success
    target = ORIGIN + np.array([60.5, 20.5]) * RES
    result = send(target)
    plan = plans.wait_for(1, timeout=5.0, predicate=lambda m: len(m.poses) >= 2 and np.allclose(
        path_cells(m)[-1], [60.5, 20.5], atol=1e-6))[-1]
    assert gg.path_is_clear(grid / 100.0, path_cells(plan))
    ee['xy'] = target
    ros_graph.wait_until(result.done, 10.0, 'the reachable goal to end')
    assert result.result().result.success and result.result().result.reason == 'reached'

    # a map of the wrong size is refused: the node keeps planning on the last good map
    ee['xy'] = START_XY
    bad = cost_map_msg(np.zeros((N, N)))
    bad.info.width = bad.info.height = 50
    bad.data = [0] * 2500
    plans.clear()
    map_pub.publish(bad)
    ros_graph.wait_until(lambda: 'cost map 50 x 50 refused' in node.output(), 10.0,
                         'the refusal warning')
    later = plans.wait_for(5, timeout=5.0)[-1]
    assert gg.path_is_clear(grid / 100.0, path_cells(later))
    assert node.returncode is None


def test_end_effector_outside_the_map_is_brought_in(ros_graph):
    plans = ros_graph.subscribe(Path, '/paip/plan')
    intents = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    goal_pub = ros_graph.publisher(PointStamped, '/paip/goal')
    ros_graph.start_executable('paip_planner', 'interactive_planner',
                               params={'use_sim_time': False, **SYNTHETIC})
    for topic in ('/paip/cost_map', '/paip/ee_odom', '/paip/goal'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)
    map_pub.publish(cost_map_msg(np.zeros((N, N))))
    outside = ORIGIN + np.array([50.5, -20.0]) * RES      # in front of the cabinet
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents, outside, GOAL_XY)
    plan = plans.wait_for(1, timeout=5.0, predicate=lambda m: len(m.poses) >= 3)[-1]
    cells = path_cells(plan)
    assert np.allclose(cells[0], [50.5, -20.0], atol=1e-6)
    assert np.allclose(cells[1], [50.5, 0.5], atol=1e-6)    # the nearest map cell
    assert gg.path_is_clear(np.zeros((N, N)), cells[1:])


def test_the_arm_reach_layer_keeps_plans_where_the_arm_fits(ros_graph):
    """Default parameters: a goal beside the left wall is approached, never entered."""
    from rclpy.action import ActionClient

    from paip_control.arm_params import HOME
    from paip_control.impedance import yaw_of_down_rotation
    from paip_control.kinematics import ArmModel
    from paip_control.reachability import ArmClearance, cabinet_boxes
    from paip_msgs.action import Reach
    plans = ros_graph.subscribe(Path, '/paip/plan')
    reach_layer = ros_graph.subscribe(OccupancyGrid, '/paip/planner/arm_reach', LATCHED)
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    node = ros_graph.start_executable('paip_planner', 'interactive_planner',
                                      params={'use_sim_time': False,
                                              'unreachable_confirm_s': 1.0})
    for topic in ('/paip/cost_map', '/paip/ee_odom'):   # odom is volatile: match first
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)
    map_pub.publish(cost_map_msg(np.zeros((N, N))))
    start = np.array([0.575, 0.08])    # the end effector at home
    ros_graph.stream(odom_pub, odom_at(start))
    client = ActionClient(ros_graph.node, Reach, '/paip/reach')
    ros_graph.wait_until(lambda: client.server_is_ready(), 20.0, 'the /paip/reach server')
    goal = Reach.Goal()
    goal.target.header.frame_id = 'world'
    goal.target.point.x, goal.target.point.y = 0.34, 0.33   # the elbow would be in the wall
    future = client.send_goal_async(goal)
    ros_graph.wait_until(future.done, 10.0, 'goal acceptance')
    result = future.result().get_result_async()
    ros_graph.wait_until(result.done, 30.0, 'the goal beside the wall to end')
    assert 'unreachable' in result.result().result.reason
    assert 'arm reach layer' in node.output()
    # the layer is published (latched) as the grid the planner uses: the goal's cell forbidden
    layer = reach_layer.wait_for(1, timeout=10.0)[0]
    assert (layer.info.width, layer.info.height) == (N, N)
    assert abs(layer.info.resolution - RES) < 1e-9
    values = np.asarray(layer.data, dtype=np.int8).reshape(N, N)
    assert set(np.unique(values)) == {0, 100}
    col, row = ((np.array([0.34, 0.33]) - ORIGIN) / RES).astype(int)
    assert values[row, col] == 100
    assert f'{int(np.sum(values == 100))} of {N * N} cells forbidden' in node.output()
    seen = [path_cells(m) * RES + ORIGIN for m in plans.messages if len(m.poses) >= 2]
    assert seen, 'the planner approached the goal'
    model = ArmModel(base_xyz=(0.575, -0.03, 0.25))
    try:
        home = np.asarray(HOME)
        arm = ArmClearance(model, home, yaw_of_down_rotation(model.pose(home)[1]),
                           cabinet_boxes((0.30, 0.05), (0.85, 0.60), 0.75))
        # every vertex after the first (where the arm is): the arm clears the cabinet there
        # (arm_clearance_m 1 cm, less the interpolation between the 2 cm samples)
        vertices = {tuple(np.round(v, 4)) for path in seen for v in path[1:]}
        assert min(arm.posture((x, y, 0.10)).clearance_m for x, y in vertices) > 0.005
    finally:
        model.close()


def started_with_pool(ros_graph, params: dict):
    """The planner on wall-clock time with these parameters on a synthetic map, its inputs
    matched: (intent subscription, map, pool, end-effector and goal publishers)."""
    intents = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    pubs = (ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED),
            ros_graph.publisher(ObjectArray, '/paip/objects', LATCHED),
            ros_graph.publisher(Odometry, '/paip/ee_odom'),
            ros_graph.publisher(PointStamped, '/paip/goal'))
    ros_graph.start_executable('paip_planner', 'interactive_planner',
                               params={'use_sim_time': False, **params, **SYNTHETIC})
    for topic in ('/paip/cost_map', '/paip/objects', '/paip/ee_odom', '/paip/goal'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)
    return (intents, *pubs)


@pytest.mark.parametrize('params, recovers', [({}, True), ({'jam_recovery': True}, True),
                                              ({'inoperable_host_recovery': False}, False)])
def test_a_host_found_inoperable_under_the_push_is_pushed_another_way(ros_graph, params,
                                                                     recovers):
    """The task target inside an object the arm's push has just proven inoperable (stall: f at
    theta_max): by default (host recovery) the arm goes round it to push it another way;
    with host recovery off the target is given up at once."""
    intents, map_pub, pool_pub, odom_pub, goal_pub = started_with_pool(ros_graph, params)
    centre = ORIGIN + np.array([60.5, 50.5]) * RES
    grid = np.zeros((N, N), dtype=np.int16)
    grid[45:56, 55:66] = 100                                # the host, 6 cm square
    map_pub.publish(cost_map_msg(grid))
    host = box_object(3, 2, centre, half_m=0.03)
    host.operable, host.theta, host.trace = False, [60.0, 0.0, 20.0], 0.1
    pool = ObjectArray()
    pool.header.frame_id = 'world'
    pool.objects.append(host)
    pool_pub.publish(pool)
    ee = centre - np.array([0.045, 0.0])                    # the wrist on its left face
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents, ee, centre)
    if recovers:
        got = intents.wait_for(1, timeout=20.0,
                               predicate=lambda m: m.reason.startswith('going round object 3'))
        assert got[-1].mode == 0                            # MOTION, to a staging point
        staging = np.array([got[-1].target.x, got[-1].target.y])
        push = (centre - staging) / np.linalg.norm(centre - staging)
        assert float(push @ np.array([1.0, 0.0])) <= np.cos(np.pi / 3.0) + 1e-6   # not jammed way
        assert not any(m.mode == 2 for m in intents.messages)   # never UNREACHABLE
    else:
        got = intents.wait_for(1, timeout=20.0, predicate=lambda m: m.mode == 2)
        assert 'inside inoperable object 3' in got[-1].reason


def host_by_the_wall(ros_graph, params: dict, bottom_row: int, ee_before_m: float):
    """The planner with these parameters, a 6 cm host box from bottom_row of the map up (the
    back wall at row 100), the target at its centre, the end effector ee_before_m in front of
    that: (intent subscription, the host's centre)."""
    intents, map_pub, pool_pub, odom_pub, goal_pub = started_with_pool(ros_graph, params)
    centre = ORIGIN + np.array([50.5, bottom_row + 5.5]) * RES
    grid = np.zeros((N, N), dtype=np.int16)
    grid[bottom_row:bottom_row + 11, 45:56] = 50
    map_pub.publish(cost_map_msg(grid))
    pool = ObjectArray()
    pool.header.frame_id = 'world'
    pool.objects.append(box_object(3, 0, centre, half_m=0.03))
    pool_pub.publish(pool)
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents,
                            centre - np.array([0.0, ee_before_m]), centre)
    return intents, centre


@pytest.mark.parametrize('body_shadow_height_m', [0.0, 0.24])
def test_going_round_a_host_keeps_the_measured_body_off_it(ros_graph, body_shadow_height_m):
    """A host box 1 cm off the back wall, the target at its centre: host re-aiming goes round
    it to push it along the wall. With the arm's body measured up to 24 cm (the links above
    the wrist stand 10 cm out of it towards +x) the push starts further back on the same line
    than the wrist alone needs (6 cm behind the box's rear face)."""
    intents, centre = host_by_the_wall(      # 1.1 cm off the back wall
        ros_graph, {'host_push_staging': True, 'body_shadow_height_m': body_shadow_height_m},
        87, 0.16)
    got = intents.wait_for(1, timeout=20.0,
                           predicate=lambda m: m.reason.startswith('going round object 3'))
    staging = np.array([got[-1].target.x, got[-1].target.y])
    assert staging[1] == pytest.approx(centre[1], abs=1e-6)     # along the wall
    behind_m = float(np.linalg.norm(staging - centre))
    if body_shadow_height_m == 0.0:
        assert behind_m == pytest.approx(0.03 + 0.06, abs=0.005)
    else:
        assert behind_m > 0.03 + 0.09


def test_a_host_perceived_to_the_edge_of_its_room_is_then_pushed_along_the_wall(ros_graph):
    """host_push_after_perception: a host box half a cell off the back wall is perceived the
    way the arm comes; with the wrist at it and under 1 cm of room on the cost map, that
    perception ends before the box jams, and the clearing push goes round it instead."""
    intents, centre = host_by_the_wall(      # 0.55 cm off the back wall, the wrist 5 cm before
        ros_graph, {'host_push_after_perception': True}, 88, 0.08)
    got = intents.wait_for(1, timeout=20.0,
                           predicate=lambda m: m.reason.startswith('going round object 3'))
    seen = intents.snapshot()
    assert any(m.mode == 1 and m.object_id == 3 for m in seen)  # perceived first
    staging = np.array([got[-1].target.x, got[-1].target.y])
    assert staging[1] == pytest.approx(centre[1], abs=1e-6)     # to push it along the wall
    assert not any(m.mode == 2 for m in seen)                   # never UNREACHABLE


@pytest.mark.parametrize('side_steps', [2, None])
def test_held_beside_the_task_target_the_arm_steps_aside_and_comes_again(ros_graph,
                                                                        side_steps):
    """The wrist held on the face of the operable object holding the task target (no progress
    for the allowance): with side steps on it heads for a point side_step_m (4 cm) to one side
    of the target, square to its push, then for the target again, then for the other side; by
    default (off) it only presses on."""
    side_step_m = 0.04
    params = {'progress_time_allowance_s': 1.0, 'side_step_s': 1.0}
    if side_steps is not None:
        params['side_steps'] = side_steps
    intents, map_pub, pool_pub, odom_pub, goal_pub = started_with_pool(ros_graph, params)
    centre = ORIGIN + np.array([60.5, 50.5]) * RES
    grid = np.zeros((N, N), dtype=np.int16)
    grid[45:56, 55:66] = 50                                 # the host, 6 cm square, operable
    map_pub.publish(cost_map_msg(grid))
    pool = ObjectArray()
    pool.header.frame_id = 'world'
    pool.objects.append(box_object(3, 2, centre, half_m=0.03))
    pool_pub.publish(pool)
    ee = centre - np.array([0.045, 0.0])                    # held on its left face
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents, ee, centre)

    def stepping(m: MotionIntent) -> bool:
        return m.reason.startswith('held beside the task target: stepping aside')
    if side_steps is None:
        t0 = stamp_seconds(intents.wait_for(1, timeout=20.0)[0].header.stamp)
        intents.wait_for(1, timeout=20.0,                   # well past the 1 s allowance
                         predicate=lambda m: stamp_seconds(m.header.stamp) >= t0 + 3.0)
        assert not any(stepping(m) for m in intents.messages)
        return
    first = intents.wait_for(1, timeout=20.0, predicate=stepping)[-1]
    side = np.array([first.target.x, first.target.y]) - centre
    assert np.linalg.norm(side) == pytest.approx(side_step_m, abs=1e-6)
    assert abs(side[0]) < 1e-6                              # square to the push along +x
    again = intents.wait_for(1, timeout=20.0, predicate=lambda m: not stepping(m)
                             and np.allclose([m.target.x, m.target.y], centre))
    assert again[-1].mode == 0                              # MOTION to the target again
    second = intents.wait_for(1, timeout=20.0, predicate=lambda m: stepping(m) and
                              (m.target.y - centre[1]) * side[1] < 0.0)[-1]
    assert np.hypot(second.target.x - centre[0], second.target.y - centre[1]) == \
        pytest.approx(side_step_m, abs=1e-6)                # the other side
