"""interactive_planner: replans at 50 Hz (sim time) on the operational cost map (thin ROS layer).

Subscriptions only store the latest input; a timer on the node clock (so /clock when
use_sim_time is true) wakes a worker thread that plans with planning_core and publishes
/paip/plan, /paip/planner/stats and /paip/motion_intent. Planning therefore never blocks the
executor: subscriptions and the Reach action keep flowing while OMPL runs. The Reach goal is a
coroutine awaiting a future the worker completes, so a single-threaded executor suffices (one
Python thread fewer competing for the GIL than a multi-threaded one). A tick that arrives
while a replan is still running is merged into the next one (the rate stat shows it); a new cost
map wakes the worker at once, so map-to-plan latency does not wait for the next tick.
"""
from __future__ import annotations

import threading
import time
from collections import deque

import numpy as np
from geometry_msgs.msg import Point, PointStamped, PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from paip_msgs.action import Reach
from paip_msgs.msg import MotionIntent, ObjectArray, PlannerStats
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from rclpy.task import Future
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from paip_bringup.node_main import run_node
from paip_bringup.params import ParameterError, ParamSpec, declare_parameters
from paip_planner import grid_geometry as gg
from paip_planner.motion_intent import (MODE_NAMES, MOTION, PERCEPTION, UNREACHABLE, Intent,
                                        MotionIntention)
from paip_planner.planning_core import GridPlanner, choose_path
from paip_planner.ros_convert import GridFrame, finite, occupancy_to_cost, pool_from_msg

PARAMS = (
    ParamSpec('replan_rate_hz', 50.0, 'Replans per second of node-clock (sim) time.',
              min=1.0, max=200.0),
    ParamSpec('time_limit_s', 0.012, 'Planning budget of one replan, s.', min=0.001, max=1.0),
    ParamSpec('range_cells', 10.0, 'RRT-Connect extension length, cells.', min=0.5, max=1000.0),
    ParamSpec('cost_weight', 10.0, 'w in J = length + w * integral of operational cost.',
              min=0.0, max=1000.0),
    ParamSpec('free_first', True, 'Plan through free cells first, operable cells when needed.'),
    ParamSpec('unknown_cost', 0.0, 'Cost given to unknown (-1) cells.', min=0.0, max=0.999),
    ParamSpec('ee_height_m', 0.10, 'z of the published plan above the shelf, m.',
              min=0.0, max=1.0),
    ParamSpec('workspace_min_xy', [0.30, 0.05], 'Workspace lower corner in world, m.'),
    ParamSpec('workspace_max_xy', [0.85, 0.60], 'Workspace upper corner in world, m.'),
    ParamSpec('grid_size', 100, 'Cells per side of the cost map.', min=2, max=1024),
    ParamSpec('goal_tolerance_m', 0.01, 'Reach success distance when a goal asks for 0, m.',
              min=0.0005, max=0.5),
    ParamSpec('reach_timeout_s', 120.0, 'Sim seconds before a Reach goal is aborted.',
              min=0.1, max=3600.0),
    ParamSpec('t_conf', 0.5, 'Tr(P) at or below which an object counts as modelled.',
              min=0.0, max=1e9),
    ParamSpec('footprint_margin_m', 0.005, 'An object lies on the path within this distance, m.',
              min=0.0, max=0.1),
    ParamSpec('perception_timeout_s', 15.0,
              'Sim seconds one object may be perceived before its estimate is used as it is.',
              min=0.1, max=1e6),
    ParamSpec('seed', 0, 'Seed of the planner optimiser.', min=0, max=2**31 - 1),
)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
THROTTLE_S = 2.0


class InteractivePlannerNode(Node):
    """The planner node; all planning happens in ``_worker`` (see the module docstring)."""

    def __init__(self):
        super().__init__('interactive_planner')
        self.p = declare_parameters(self, PARAMS)
        lo, hi = np.array(self.p.workspace_min_xy), np.array(self.p.workspace_max_xy)
        if lo.shape != (2,) or hi.shape != (2,) or np.any(hi <= lo):
            raise ParameterError('workspace_min_xy / workspace_max_xy must be 2 values, min < max')
        self.frame = GridFrame(tuple(lo), float((hi - lo)[0] / self.p.grid_size))
        n = self.p.grid_size
        self.planner = GridPlanner(range_cells=self.p.range_cells, cost_weight=self.p.cost_weight,
                                   free_first=self.p.free_first, expected_shape=(n, n),
                                   seed=self.p.seed)
        self.intention = MotionIntention(self.p.t_conf, self.p.footprint_margin_m,
                                         self.p.perception_timeout_s)
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self.stop = threading.Event()
        self.grid: np.ndarray | None = None
        self.grid_stamp = None
        self.grid_version = 0
        self.ee_xy: np.ndarray | None = None
        self.task_target: np.ndarray | None = None
        self.objects = []
        self.last_path: np.ndarray | None = None   # cell coordinates
        self.last_intent: Intent | None = None
        self.reach: dict | None = None             # the active Reach goal, judged by the worker
        self.replans = 0
        self.failures = 0
        self.replan_times: deque[float] = deque()
        self.create_subscription(OccupancyGrid, '/paip/cost_map', self._on_cost_map, LATCHED)
        self.create_subscription(Odometry, '/paip/ee_odom', self._on_odom, 10)
        self.create_subscription(PointStamped, '/paip/goal', self._on_goal, 10)
        self.create_subscription(ObjectArray, '/paip/objects', self._on_objects, LATCHED)
        self.plan_pub = self.create_publisher(Path, '/paip/plan', 10)
        self.stats_pub = self.create_publisher(PlannerStats, '/paip/planner/stats', 10)
        self.intent_pub = self.create_publisher(MotionIntent, '/paip/motion_intent', 10)
        self.action = ActionServer(self, Reach, '/paip/reach', self._execute_reach,
                                   goal_callback=self._on_reach_goal,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT)
        self.create_timer(1.0 / self.p.replan_rate_hz, self.wake.set)
        self.worker = threading.Thread(target=self._worker, name='planner', daemon=True)
        self.worker.start()

    # --- inputs (executor thread): store the latest good value ----------------------------
    def _warn(self, text: str) -> None:
        self.get_logger().warn(text, throttle_duration_sec=THROTTLE_S)

    def _on_cost_map(self, msg: OccupancyGrid) -> None:
        info, n = msg.info, self.p.grid_size
        if info.width != n or info.height != n:
            return self._warn(f'cost map {info.width} x {info.height} refused: grid_size is {n}')
        if abs(info.resolution - self.frame.resolution_m) > 1e-6 or abs(
                info.origin.position.x - self.frame.origin[0]) > 1e-6 or abs(
                info.origin.position.y - self.frame.origin[1]) > 1e-6:
            return self._warn('cost map origin/resolution disagree with the workspace: refused')
        try:
            grid = occupancy_to_cost(msg.data, n, n, self.p.unknown_cost)
        except ValueError as error:
            return self._warn(f'cost map refused: {error}')
        with self.lock:
            self.grid, self.grid_stamp = grid, msg.header.stamp
            self.grid_version += 1
        self.wake.set()  # a new map is planned on at once, not at the next tick

    def _on_odom(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        if not finite(p.x, p.y):
            return self._warn('ee_odom with a non-finite position ignored')
        with self.lock:
            self.ee_xy = np.array([p.x, p.y])

    def _on_goal(self, msg: PointStamped) -> None:
        if msg.header.frame_id not in ('', 'world') or not finite(msg.point.x, msg.point.y):
            return self._warn(f'goal refused (frame "{msg.header.frame_id}" or non-finite)')
        with self.lock:
            self.task_target = np.array([msg.point.x, msg.point.y])

    def _on_objects(self, msg: ObjectArray) -> None:
        objects = pool_from_msg(msg)
        with self.lock:
            self.objects = objects

    # --- Reach action: the coroutine waits on a future the worker completes --------------
    def _on_reach_goal(self, goal) -> GoalResponse:
        t = goal.target
        if t.header.frame_id not in ('', 'world') or not finite(t.point.x, t.point.y):
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def _execute_reach(self, handle):
        """Register the goal and wait (without holding an executor thread) for the worker.

        The worker judges the goal after every replan (``_update_reach``): feedback, success
        within the tolerance, abort when unreachable / timed out / preempted, cancel.
        """
        target = np.array([handle.request.target.point.x, handle.request.target.point.y])
        done = Future()
        with self.lock:
            self.task_target = target
            self.reach = {'handle': handle, 'target': target, 'done': done,
                          'tolerance': handle.request.tolerance_m or self.p.goal_tolerance_m,
                          'start': self.get_clock().now()}
        return await done

    def _update_reach(self) -> None:
        """Worker side of the Reach action: judge the active goal once."""
        with self.lock:
            reach, ee, intent, current = self.reach, self.ee_xy, self.last_intent, self.task_target
        if reach is None:
            return
        handle, target = reach['handle'], reach['target']
        distance = float(np.linalg.norm(ee - target)) if ee is not None else float('inf')
        result = Reach.Result(final_distance_m=distance)
        elapsed_s = (self.get_clock().now() - reach['start']).nanoseconds * 1e-9
        if not handle.is_active:
            result.reason = 'no longer active'
        elif handle.is_cancel_requested:
            handle.canceled()
            result.reason = 'canceled'
        elif current is None or not np.array_equal(current, target):
            handle.abort()
            result.reason = 'preempted by a new goal'
        elif distance <= reach['tolerance']:
            handle.succeed()
            result.success, result.reason = True, 'reached'
        elif intent is not None and intent.mode == UNREACHABLE and np.array_equal(
                np.asarray(intent.target), target):
            handle.abort()
            result.reason = f'unreachable: {intent.reason}'
        elif elapsed_s > self.p.reach_timeout_s:
            handle.abort()
            result.reason = 'timeout'
        else:
            handle.publish_feedback(Reach.Feedback(
                distance_m=distance, mode=intent.mode if intent is not None else MOTION))
            return
        with self.lock:
            if self.reach is reach:
                self.reach = None
        reach['done'].set_result(result)

    # --- planning (worker thread) --------------------------------------------------------
    def _worker(self) -> None:
        version = -1
        while not self.stop.is_set():
            woke = self.wake.wait(0.1)  # the timeout keeps Reach cancels alive if /clock stops
            self.wake.clear()
            with self.lock:
                grid, grid_version, grid_stamp = self.grid, self.grid_version, self.grid_stamp
                ee, task, objects = self.ee_xy, self.task_target, self.objects
            try:
                if woke and grid is not None and ee is not None and task is not None:
                    if grid_version != version:
                        self.planner.set_map(grid)
                        version = grid_version
                    self._replan(ee, task, objects, grid_stamp)
                self._update_reach()
            except Exception as error:  # noqa: BLE001 - keep planning; say why once in a while
                self.get_logger().error(f'replan failed: {error!r}', throttle_duration_sec=1.0)

    def _replan(self, ee: np.ndarray, task: np.ndarray, objects, grid_stamp) -> None:
        t0 = time.perf_counter()
        world_path = (self.frame.to_world(self.last_path) if self.last_path is not None
                      else np.zeros((0, 2)))
        now_s = self.get_clock().now().nanoseconds * 1e-9
        intent = self.intention.update(task, world_path, objects, ee, now_s)
        ee_cells = self.frame.to_cells(ee)
        start = self._nearest_traversable(ee_cells)
        result = None
        if intent.mode != UNREACHABLE:
            goal = self.frame.to_cells(intent.target)
            if intent.mode == PERCEPTION:
                goal = self._nearest_traversable(goal)
            result = self.planner.plan(start, goal, self.p.time_limit_s)
            if not result.success:
                intent = MotionIntention.planner_verdict(intent, result.reason)
            elif not np.array_equal(start, ee_cells):
                # the end effector is outside the map (arriving at the cabinet) or in a cell
                # marked inoperable (it is in contact there): first move to the planned start
                result.path = np.vstack([ee_cells, result.path])
        self.replans += 1
        path, reused = choose_path(result, self.last_path, self.planner.cost,
                                   allow_reuse=intent.mode != UNREACHABLE)
        if result is None or not result.success:
            self.failures += 1
            self.get_logger().warn(
                f'replan failed: {result.reason if result else intent.reason}'
                f'{" (last path reused)" if reused else ""}', throttle_duration_sec=THROTTLE_S)
        if path is None:
            path = ee_cells[None, :]   # hold where the end effector is
        else:
            self.last_path = path
        with self.lock:
            self.last_intent = intent
        self._publish(path, result, reused, intent, task, grid_stamp, time.perf_counter() - t0)

    def _nearest_traversable(self, goal: np.ndarray) -> np.ndarray:
        """The point if it lies in a map cell below cost 1, else the nearest such cell's centre.

        For a perception target: an object's edge to touch it; for the end effector: the way
        into the map (arriving from outside it, or standing in a cell marked inoperable).
        """
        cost = self.planner.cost
        h, w = cost.shape
        inside = 0.0 <= goal[0] < w and 0.0 <= goal[1] < h
        c, r = int(np.clip(goal[0], 0, w - 1)), int(np.clip(goal[1], 0, h - 1))
        if inside and cost[r, c] < 1.0:
            return goal
        if cost[r, c] < 1.0:
            return np.array([c + 0.5, r + 0.5])
        rows, cols = np.nonzero(cost < 1.0)
        if len(rows) == 0:
            return goal
        k = int(np.argmin((rows - r) ** 2 + (cols - c) ** 2))
        return np.array([cols[k] + 0.5, rows[k] + 0.5])

    def _publish(self, path_cells: np.ndarray, result, reused: bool, intent: Intent,
                 task: np.ndarray, grid_stamp, solve_time_s: float) -> None:
        now = self.get_clock().now()
        stamp = now.to_msg()
        plan = Path()
        plan.header.stamp, plan.header.frame_id = stamp, 'world'
        for x, y in self.frame.to_world(path_cells):
            pose = PoseStamped()
            pose.header = plan.header
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            pose.pose.position.z = self.p.ee_height_m
            pose.pose.orientation.w = 1.0
            plan.poses.append(pose)
        self.plan_pub.publish(plan)
        now_s = now.nanoseconds * 1e-9
        self.replan_times.append(now_s)
        while self.replan_times and self.replan_times[0] < now_s - 1.0:
            self.replan_times.popleft()
        length, op_cost = gg.path_length_and_cost(self.planner.cost, path_cells)
        res = self.frame.resolution_m
        stats = PlannerStats(planner='rrtconnect', solved=bool(len(path_cells) > 1),
                             exact=bool(result is not None and result.success),
                             reused_last_path=reused, solve_time_s=solve_time_s,
                             path_length_m=length * res, path_operational_cost=op_cost * res,
                             replans=self.replans, failures=self.failures,
                             replan_rate_hz=float(len(self.replan_times)),
                             failure_reason='' if result is not None and result.success else (
                                 result.reason if result is not None else intent.reason))
        stats.header.stamp, stats.header.frame_id = stamp, 'world'
        if grid_stamp is not None:
            stats.cost_map_age_s = now_s - (grid_stamp.sec + grid_stamp.nanosec * 1e-9)
        self.stats_pub.publish(stats)
        msg = MotionIntent(mode=intent.mode, object_id=int(intent.object_id),
                           reason=intent.reason)
        msg.header.stamp, msg.header.frame_id = stamp, 'world'
        msg.target = Point(x=float(intent.target[0]), y=float(intent.target[1]),
                           z=self.p.ee_height_m)
        msg.task_target = Point(x=float(task[0]), y=float(task[1]), z=self.p.ee_height_m)
        self.intent_pub.publish(msg)
        if self.last_intent is None or intent.mode != getattr(self, '_logged_mode', None):
            self._logged_mode = intent.mode
            self.get_logger().info(f'intent {MODE_NAMES[intent.mode]}: {intent.reason}')

    def close(self) -> None:
        """Stop the worker before the node is destroyed (called by run_node)."""
        self.stop.set()
        self.wake.set()
        self.worker.join(timeout=2.0)


def main(args=None) -> int:
    """Entry point of ``ros2 run paip_planner interactive_planner``."""
    return run_node(InteractivePlannerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
