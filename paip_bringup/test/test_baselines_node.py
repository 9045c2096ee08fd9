"""baseline_planner on a real ROS graph: same topics, stats and action as interactive_planner."""
import itertools
import pathlib

import numpy as np
import pytest
from geometry_msgs.msg import Point32, PointStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from paip_msgs.action import Reach
from paip_msgs.msg import InteractionObject, MotionIntent, ObjectArray, PlannerStats
from rclpy.action import ActionClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from ament_index_python.packages import get_package_share_directory

from paip_bringup.ros_messages import occupancy_grid_msg
from paip_bringup.testing import (NODE_START_TIMEOUT_S, goal_at, odom_at,
                                  stream_ee_and_send_goal)
from paip_planner import grid_geometry as gg

pytestmark = pytest.mark.integration
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
YAML = pathlib.Path(get_package_share_directory('paip_bringup')) / 'config' / 'paip_bringup.yaml'
ORIGIN = np.array([0.30, 0.05])
RES = 0.0055
N = 100
START_XY = np.array([0.575, 0.08])
GOAL_XY = np.array([0.575, 0.50])


def start_planner(graph, params: dict):
    """The installed executable with the graph parameter file, plus the test's overrides.

    The graph file runs every node on sim time; tests that publish no /clock say so.
    """
    return graph.start_executable('paip_bringup', 'baseline_planner', params_file=YAML,
                                  params={'use_sim_time': False, **params})


def cost_map_msg(values: np.ndarray) -> OccupancyGrid:
    """The test grid (cost 0 to 100) on the test geometry."""
    return occupancy_grid_msg(np.asarray(values, dtype=np.int8), ORIGIN, RES)


def to_cells(xy):
    return (np.asarray(xy) - ORIGIN) / RES


def path_xy(msg: Path) -> np.ndarray:
    return np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])


def sim_clock(graph):
    """Publish /clock at about real time, as the bridge does."""
    sim_ns = itertools.count(10_000_000, 10_000_000)

    def clock() -> Clock:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(next(sim_ns), 1_000_000_000)
        return msg
    graph.stream(graph.publisher(Clock, '/clock', 10), clock, period_s=0.01)


def test_model_baseline_plans_around_objects_and_gives_up_on_an_occupied_goal(ros_graph):
    sim_clock(ros_graph)
    plans = ros_graph.subscribe(Path, '/paip/plan')
    stats = ros_graph.subscribe(PlannerStats, '/paip/planner/stats')
    intents = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    goal_pub = ros_graph.publisher(PointStamped, '/paip/goal')
    start_planner(ros_graph, {'method': 'model', 'use_sim_time': True})
    for topic in ('/paip/cost_map', '/paip/ee_odom', '/paip/goal', '/clock'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)

    grid = np.zeros((N, N), dtype=np.int16)
    grid[35:55, 30:60] = 40               # an operable object across the straight line
    goal_xy = np.array([0.70, 0.50])      # off to one side, so the field slides around it
    map_pub.publish(cost_map_msg(grid))
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents, START_XY, goal_xy)

    def reaches_goal(msg: Path) -> bool:
        xy = path_xy(msg)
        return len(xy) >= 2 and np.allclose(xy[-1], goal_xy, atol=1e-9)
    plan = plans.wait_for(1, timeout=10.0, predicate=reaches_goal)[-1]
    xy = path_xy(plan)
    assert np.allclose(xy[0], START_XY, atol=1e-9) and plan.header.frame_id == 'world'
    assert plan.poses[0].pose.position.z == pytest.approx(0.10)
    assert gg.path_is_clear(grid / 100.0, to_cells(xy), limit=0.01)   # never crosses an object
    done = stats.wait_for(1, timeout=5.0, predicate=lambda m: m.exact)[-1]
    assert done.planner == 'apf' and done.solved and done.failure_reason == ''
    assert done.path_length_m > np.linalg.norm(goal_xy - START_XY)     # a detour
    assert done.path_operational_cost == pytest.approx(0.0)

    # the goal inside the object: the baseline cannot push, Reach is aborted as unreachable
    client = ActionClient(ros_graph.node, Reach, '/paip/reach')
    ros_graph.wait_until(lambda: client.server_is_ready(), 10.0, 'the Reach action server')
    inside = ORIGIN + np.array([45.5, 45.5]) * RES
    request = Reach.Goal(target=goal_at(inside), tolerance_m=0.005)
    goal_future = client.send_goal_async(request)
    ros_graph.wait_until(goal_future.done, 10.0, 'Reach goal acceptance')
    assert goal_future.result().accepted
    result_future = goal_future.result().get_result_async()
    ros_graph.wait_until(result_future.done, 15.0, 'the Reach result')
    result = result_future.result().result
    assert not result.success and result.reason.startswith('unreachable: goal inside an object')
    intent = intents.wait_for(1, timeout=5.0,
                              predicate=lambda m: m.mode == MotionIntent.UNREACHABLE)[-1]
    assert np.allclose([intent.task_target.x, intent.task_target.y], inside)
    failed = stats.wait_for(1, timeout=5.0, predicate=lambda m: not m.exact)[-1]
    assert 'goal inside an object' in failed.failure_reason and failed.failures >= 1


def fixed_object(oid: int, centre, half: float) -> InteractionObject:
    o = InteractionObject(id=oid, state=InteractionObject.MODELLED, operable=False, trace=0.01)
    o.theta = [400.0, 400.0, 20.0]
    o.centroid.x, o.centroid.y = float(centre[0]), float(centre[1])
    for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        o.footprint.points.append(Point32(x=float(centre[0] + dx * half),
                                          y=float(centre[1] + dy * half)))
    return o


def test_simulation_baseline_rolls_out_candidates_and_avoids_a_fixed_object(ros_graph):
    plans = ros_graph.subscribe(Path, '/paip/plan')
    stats = ros_graph.subscribe(PlannerStats, '/paip/planner/stats')
    objects_pub = ros_graph.publisher(ObjectArray, '/paip/objects', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    start_planner(ros_graph, {'method': 'simulation', 'sim.replan_rate_hz': 2.0,
                              'sim.candidate_count': 12, 'seed': 3})
    for topic in ('/paip/objects', '/paip/ee_odom', '/paip/cost_map'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)
    map_pub.publish(cost_map_msg(np.zeros((N, N))))   # the goal's cell is free
    ros_graph.stream(odom_pub, odom_at(START_XY))
    # the goal through Reach, whose acceptance says it arrived: no intent answers it before
    # the pool does
    client = ActionClient(ros_graph.node, Reach, '/paip/reach')
    ros_graph.wait_until(lambda: client.server_is_ready(), 10.0, 'the Reach action server')
    goal_future = client.send_goal_async(Reach.Goal(target=goal_at(GOAL_XY), tolerance_m=0.005))
    ros_graph.wait_until(goal_future.done, 10.0, 'Reach goal acceptance')
    assert goal_future.result().accepted
    # no pool yet: no plan through a scene it has not perceived (4 replan periods at 2 Hz; the
    # straight line through the empty scene would be planned in the first one)
    with pytest.raises(TimeoutError):
        stats.wait_for(1, timeout=2.0)
    centre, half = np.array([0.575, 0.28]), 0.05
    pool = ObjectArray()
    pool.objects = [fixed_object(4, centre, half)]
    objects_pub.publish(pool)

    ok = stats.wait_for(1, timeout=20.0, predicate=lambda m: m.exact)[-1]
    assert ok.planner == 'simulation_bspline' and ok.solve_time_s > 0.0
    plan = plans.wait_for(1, timeout=5.0, predicate=lambda m: len(m.poses) > 2)[-1]
    xy = path_xy(plan)
    assert np.allclose(xy[0], START_XY, atol=1e-9) and np.allclose(xy[-1], GOAL_XY, atol=1e-9)
    # the chosen spline keeps the probe (radius 3 cm) off the fixed footprint
    inside = np.all(np.abs(xy - centre) < half + 0.02, axis=1)
    assert not inside.any()


@pytest.mark.parametrize('occupancy_from', ['cost_map', 'pool'])
def test_simulation_baseline_judges_an_occupied_goal_on_the_cost_map(ros_graph, occupancy_from):
    """The goal in an object the cost map shows but no pool footprint covers (touched on one
    side only): refused at once on the map, as the model-based baseline refuses it; judged on
    the pool alone (the old behaviour, kept as an option) it is planned to."""
    stats = ros_graph.subscribe(PlannerStats, '/paip/planner/stats')
    objects_pub = ros_graph.publisher(ObjectArray, '/paip/objects', LATCHED)
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    start_planner(ros_graph, {'method': 'simulation', 'sim.replan_rate_hz': 5.0,
                              'sim.goal_occupancy_from': occupancy_from})
    for topic in ('/paip/objects', '/paip/ee_odom', '/paip/cost_map'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)
    goal_cell = to_cells(GOAL_XY).astype(int)
    grid = np.zeros((N, N))
    grid[goal_cell[1] - 6:goal_cell[1] + 6, goal_cell[0] - 6:goal_cell[0] + 6] = 30   # movable
    map_pub.publish(cost_map_msg(grid))
    touched = fixed_object(2, GOAL_XY - [0.0, 0.04], 0.005)     # a sliver on the near side
    touched.operable, touched.state = True, InteractionObject.UNMODELLED
    pool = ObjectArray()
    pool.objects = [touched]
    objects_pub.publish(pool)
    ros_graph.stream(odom_pub, odom_at(START_XY))

    client = ActionClient(ros_graph.node, Reach, '/paip/reach')
    ros_graph.wait_until(lambda: client.server_is_ready(), 10.0, 'the Reach action server')
    goal_future = client.send_goal_async(Reach.Goal(target=goal_at(GOAL_XY), tolerance_m=0.005))
    ros_graph.wait_until(goal_future.done, 10.0, 'Reach goal acceptance')
    if occupancy_from == 'pool':
        stats.wait_for(1, timeout=20.0, predicate=lambda m: m.exact and m.path_length_m > 0.3)
        goal_future.result().cancel_goal_async()
        return
    result_future = goal_future.result().get_result_async()
    ros_graph.wait_until(result_future.done, 20.0, 'the Reach result')
    result = result_future.result().result
    assert not result.success
    assert result.reason.startswith('unreachable: goal inside an object on the cost map (cost 30)')
    failed = stats.wait_for(1, timeout=5.0, predicate=lambda m: not m.exact)[-1]
    assert failed.planner == 'simulation_bspline' and 'cost map' in failed.failure_reason


def test_bad_method_is_refused_with_exit_status_2(ros_graph):
    process = start_planner(ros_graph, {'method': 'magic'})
    assert process.wait(timeout=20.0) == 2
    assert "'method' refused" in process.output()


def test_model_baseline_follows_into_a_local_minimum_then_gives_up(ros_graph):
    sim_clock(ros_graph)
    plans = ros_graph.subscribe(Path, '/paip/plan')
    intents = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    map_pub = ros_graph.publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom')
    goal_pub = ros_graph.publisher(PointStamped, '/paip/goal')
    start_planner(ros_graph, {'method': 'model', 'use_sim_time': True, 'give_up_after_s': 1.0})
    for topic in ('/paip/cost_map', '/paip/ee_odom', '/paip/goal', '/clock'):
        ros_graph.wait_for_subscribers(topic, timeout=NODE_START_TIMEOUT_S)
    grid = np.zeros((N, N), dtype=np.int16)
    grid[60:63, 20:80] = 100              # a cup opening towards the arm
    grid[30:63, 20:23] = 100
    grid[30:63, 77:80] = 100
    map_pub.publish(cost_map_msg(grid))
    stream_ee_and_send_goal(ros_graph, odom_pub, goal_pub, intents, START_XY, GOAL_XY)

    partial = plans.wait_for(1, timeout=10.0, predicate=lambda m: len(m.poses) >= 2)[-1]
    end = to_cells(path_xy(partial)[-1])
    assert 23 <= end[0] < 77 and 30 <= end[1] < 60           # stuck inside the cup
    assert gg.path_is_clear(grid / 100.0, to_cells(path_xy(partial)), limit=0.01)
    gave_up = intents.wait_for(1, timeout=10.0,
                               predicate=lambda m: m.mode == MotionIntent.UNREACHABLE)[-1]
    assert gave_up.reason.startswith('no path for') and 'local minimum' in gave_up.reason
