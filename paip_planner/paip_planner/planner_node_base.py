"""The ROS layer shared by every planner node that drops in for interactive_planner.

interactive_planner (PaiP) and paip_bringup's baseline_planner (the Fig. 7 baselines) speak the
same interface: they subscribe /paip/cost_map, /paip/ee_odom, /paip/goal, /paip/objects, publish
/paip/plan, /paip/planner/stats, /paip/motion_intent and serve the Reach action /paip/reach.
This base keeps that interface in one place so the nodes cannot drift apart: input validation
(bad input gets a throttled warning and the last good value), the Reach goal's judgement, the
worker thread woken by a node-clock timer, and the message building of the outputs. A subclass
says only what differs: how a plan is made (``_work``), how the cost map and the object pool
are stored, and its own parameters.
"""
from __future__ import annotations

import threading
import time
from collections import deque

import numpy as np
from geometry_msgs.msg import Point, PointStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from paip_msgs.action import Reach
from paip_msgs.msg import MotionIntent, ObjectArray, PlannerStats
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from paip_bringup.paip_node import PaipNode
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future

from paip_bringup.params import ParamSpec, declare_parameters
from paip_bringup.ros_messages import occupancy_grid_msg, path_msg
from paip_control.arm_params import (ARM_MODEL_PARAMS, CABINET_HEIGHT, WORKSPACE_MAX,
                                     WORKSPACE_MIN, arm_clearance_from_params,
                                     workspace_from_params)
from paip_planner import grid_geometry as gg
from paip_planner.motion_intent import MOTION, UNREACHABLE, Intent
from paip_planner.ros_convert import GridFrame, finite, occupancy_to_cost
from paip_planner.sim_rate import SimRate

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
THROTTLE_S = 2.0

# The parameters every drop-in planner node declares (same names, meaning and ranges, so one
# launch file and one closed-loop configuration serve all of them).
EE_HEIGHT = ParamSpec('ee_height_m', 0.10, 'z of the published plan above the shelf, m.',
                      min=0.0, max=1.0)
WORKSPACE = (
    WORKSPACE_MIN,
    WORKSPACE_MAX,
    ParamSpec('grid_size', 100, 'Cells per side of the cost map.', min=2, max=1024),
)
# What keeps the arm's body off the cabinet (paip_control.reachability): the arm's model, the
# cabinet's height, and the least clearance of an end-effector cell.
ARM_REACH = (
    *ARM_MODEL_PARAMS,
    CABINET_HEIGHT,
    ParamSpec('arm_reach_layer', True,
              'Forbid end-effector cells where the arm at rest comes closer than '
              'arm_clearance_m to the cabinet\'s walls, back or top.'),
    ParamSpec('arm_clearance_m', 0.02,
              'Least clearance of the arm\'s body to the cabinet in an allowed cell, m.',
              min=-0.1, max=0.2),
    ParamSpec('arm_clearance_sample_m', 0.02,
              'Spacing of the posture solves the clearance is interpolated from, m.',
              min=0.002, max=0.2),
)
REACH = (
    ParamSpec('goal_tolerance_m', 0.01, 'Reach success distance when a goal asks for 0, m.',
              min=0.0005, max=0.5),
    ParamSpec('reach_timeout_s', 120.0, 'Sim seconds before a Reach goal is aborted.',
              min=0.1, max=3600.0),
)


def in_world_frame(frame_id: str, x: float, y: float) -> bool:
    """A goal point is usable: in the world frame (or unnamed) and finite."""
    return frame_id in ('', 'world') and finite(x, y)


class PlannerNodeBase(PaipNode):
    """Inputs, Reach judgement, worker thread and outputs of a drop-in planner node.

    The subclass calls ``super().__init__``, builds its planner, then ``_start`` (which creates
    the interface and starts the worker), and implements ``_work``, ``_store_cost_map`` and
    ``_objects_from_msg``.
    """

    WORKER_POLL_S = 0.1     # the worker also wakes this often without a tick
    REACH_JUDGE_HZ = 20.0   # a Reach goal is judged at least this often (sim time)
    WAKE_ON_GOAL = False    # a new /paip/goal wakes the worker at once (slow replan rates)
    JOIN_TIMEOUT_S = 2.0

    def __init__(self, name: str, params: tuple[ParamSpec, ...]):
        super().__init__(name)
        self.p = declare_parameters(self, params)
        lo, hi = workspace_from_params(self.p)
        self.workspace_lo, self.workspace_hi = lo, hi
        self.frame = GridFrame(tuple(lo), float((hi - lo)[0] / self.p.grid_size))
        self.arm_floor = self._arm_reach_floor() if self.p.arm_reach_layer else None
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self.stop = threading.Event()
        self.reach: dict | None = None   # the active Reach goal, judged by a timer
        self.grid_stamp = None
        self.grid_version = 0
        self.ee_xy: np.ndarray | None = None
        self.task_target: np.ndarray | None = None
        self.objects = []
        self.pool_received = False  # an empty pool and no pool yet are not the same scene
        self.last_intent: Intent | None = None
        self.replans = 0
        self.failures = 0
        self.replan_times: deque[float] = deque()
        self.sim_rate = SimRate()   # turns sim-time budgets into wall-clock caps

    def _arm_reach_floor(self) -> np.ndarray:
        """Cost floor of the arm's reach: 1 where the arm's body would meet the cabinet.

        Computed once at start-up (about a second): the cabinet and the arm do not change.
        Every planner applies it to each cost map, so PaiP and the baselines are kept off the
        walls alike, and the map they plan on is the one the arm can use.
        """
        n = self.p.grid_size
        clearance = arm_clearance_from_params(self.p, self.workspace_lo,
                                              self.frame.resolution_m, (n, n))
        floor = gg.arm_reach_floor(clearance, self.p.arm_clearance_m)
        self.get_logger().info(
            f'arm reach layer: {int(floor.sum())} of {floor.size} cells forbidden (the arm '
            f'would come closer than {self.p.arm_clearance_m:.3f} m to the cabinet)')
        return floor

    def _publish_arm_reach(self) -> None:
        """The arm reach layer, latched: 100 where the arm's body would meet the cabinet.

        Published once (it never changes) so that `paip topic echo`, a bag and the episode
        picture show where every planner refuses to go, and why.
        """
        self.arm_reach_pub = self.create_publisher(OccupancyGrid, '/paip/planner/arm_reach',
                                                   LATCHED)
        values = np.where(self.arm_floor >= 1.0, 100, 0).astype(np.int8)
        self.arm_reach_pub.publish(occupancy_grid_msg(
            values, self.frame.origin, self.frame.resolution_m, self.get_clock().now().to_msg()))

    def _start(self, rate_hz: float, worker_name: str) -> None:
        """Create the subscriptions, publishers, Reach server and timer; start the worker."""
        self.create_subscription(OccupancyGrid, '/paip/cost_map', self._on_cost_map, LATCHED)
        self.create_subscription(Odometry, '/paip/ee_odom', self._on_odom, 10)
        self.create_subscription(PointStamped, '/paip/goal', self._on_goal, 10)
        self.create_subscription(ObjectArray, '/paip/objects', self._on_objects, LATCHED)
        self.plan_pub = self.create_publisher(Path, '/paip/plan', 10)
        self.stats_pub = self.create_publisher(PlannerStats, '/paip/planner/stats', 10)
        self.intent_pub = self.create_publisher(MotionIntent, '/paip/motion_intent', 10)
        if self.arm_floor is not None:
            self._publish_arm_reach()
        self.action = ActionServer(self, Reach, '/paip/reach', self._execute_reach,
                                   goal_callback=self._on_reach_goal,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT)
        self.create_timer(1.0 / rate_hz, self.wake.set)
        self.create_timer(1.0 / max(rate_hz, self.REACH_JUDGE_HZ), self._update_reach)
        self.worker = threading.Thread(target=self._worker, name=worker_name, daemon=True)
        self.worker.start()

    # --- what a subclass provides ---------------------------------------------------------
    def _work(self, woke: bool) -> None:
        """One worker iteration (worker thread): plan and publish if there is reason to."""
        raise NotImplementedError

    def _store_cost_map(self, msg: OccupancyGrid, cost: np.ndarray) -> None:
        """Keep a validated cost map (``cost`` in [0, 1], rows = y); bump ``grid_version``."""
        raise NotImplementedError

    def _objects_from_msg(self, msg: ObjectArray) -> list:
        """The memory pool in the form the planner uses."""
        raise NotImplementedError

    def _unknown_cost(self) -> float:
        """Cost given to unknown (-1) cells of the cost map."""
        return 0.0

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
            cost = occupancy_to_cost(msg.data, n, n, self._unknown_cost())
        except ValueError as error:
            return self._warn(f'cost map refused: {error}')
        if self.arm_floor is not None:
            cost = np.maximum(cost, self.arm_floor)
        self._store_cost_map(msg, cost)

    def _on_odom(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        if not finite(p.x, p.y):
            return self._warn('ee_odom with a non-finite position ignored')
        with self.lock:
            self.ee_xy = np.array([p.x, p.y])

    def _on_goal(self, msg: PointStamped) -> None:
        if not in_world_frame(msg.header.frame_id, msg.point.x, msg.point.y):
            return self._warn(f'goal refused (frame "{msg.header.frame_id}" or non-finite)')
        with self.lock:
            self.task_target = np.array([msg.point.x, msg.point.y])
        if self.WAKE_ON_GOAL:
            self.wake.set()

    def _on_objects(self, msg: ObjectArray) -> None:
        objects = self._objects_from_msg(msg)
        with self.lock:
            self.objects = objects
            self.pool_received = True

    # --- Reach action -----------------------------------------------------------------------
    def _on_reach_goal(self, goal) -> GoalResponse:
        t = goal.target
        if not in_world_frame(t.header.frame_id, t.point.x, t.point.y):
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def _execute_reach(self, handle):
        """Register the goal and wait (without holding an executor thread) for its verdict.

        A timer judges the goal at the replan rate, at least REACH_JUDGE_HZ, however long the
        worker takes over a replan (``_update_reach``): feedback, success within the tolerance,
        abort when unreachable / timed out / preempted, cancel. A coroutine, not a loop in a
        reentrant callback: every node of the composed graph then runs on one single-threaded
        executor (graph.run_composed).
        """
        target = np.array([handle.request.target.point.x, handle.request.target.point.y])
        done = Future()
        with self.lock:
            self.task_target = target
            self.last_intent = None
            self.reach = {'handle': handle, 'target': target, 'done': done,
                          'tolerance': self._reach_tolerance(handle),
                          'start': self.get_clock().now()}
        self.wake.set()   # plan for the new goal at once, not at the next tick
        return await done

    def _update_reach(self) -> None:
        """Timer side of the Reach action: judge the active goal once."""
        with self.lock:
            reach = self.reach
        if reach is None:
            return
        result = self._judge_reach(reach['handle'], reach['target'], reach['tolerance'],
                                   reach['start'])
        if result is None:
            return
        with self.lock:
            if self.reach is reach:
                self.reach = None
        reach['done'].set_result(result)

    def _reach_tolerance(self, handle) -> float:
        return handle.request.tolerance_m or self.p.goal_tolerance_m

    def _judge_reach(self, handle, target: np.ndarray, tolerance_m: float, start):
        """Judge a Reach goal once: the Result once it ended (terminal state set), else None.

        Success within the tolerance; abort when preempted by a new goal, declared unreachable
        by the planner or timed out; cancel on request; otherwise publish feedback.
        """
        with self.lock:
            ee, intent, current = self.ee_xy, self.last_intent, self.task_target
        distance = float(np.linalg.norm(ee - target)) if ee is not None else float('inf')
        result = Reach.Result(final_distance_m=distance)
        elapsed_s = (self.get_clock().now() - start).nanoseconds * 1e-9
        if not handle.is_active:
            result.reason = 'no longer active'
        elif handle.is_cancel_requested:
            handle.canceled()
            result.reason = 'canceled'
        elif current is None or not np.array_equal(current, target):
            handle.abort()
            result.reason = 'preempted by a new goal'
        elif distance <= tolerance_m:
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
            return None
        return result

    # --- worker thread ----------------------------------------------------------------------
    def _worker(self) -> None:
        while not self.stop.is_set():
            woke = self.wake.wait(self.WORKER_POLL_S)  # the timeout keeps Reach alive if /clock
            if woke:                                   # stops
                self.wake.clear()
            self.sim_rate.update(self.get_clock().now().nanoseconds * 1e-9, time.perf_counter())
            try:
                self._work(woke)
            except Exception as error:  # noqa: BLE001 - keep planning; say why once in a while
                if self.stop.is_set() or not self.context.ok():
                    break             # shutting down: publishers are gone
                self.get_logger().error(f'replan failed: {error!r}', throttle_duration_sec=1.0)

    # --- outputs (worker thread) ------------------------------------------------------------
    def _publish_plan(self, world_path: np.ndarray, stamp) -> None:
        """/paip/plan: the path in world at ee_height_m."""
        self.plan_pub.publish(path_msg(world_path, stamp, 'world', self.p.ee_height_m))

    def _count_replan(self, now_s: float) -> float:
        """Record a replan at node-clock time now_s; the replans within the last second."""
        self.replan_times.append(now_s)
        while self.replan_times and self.replan_times[0] < now_s - 1.0:
            self.replan_times.popleft()
        return float(len(self.replan_times))

    def _publish_stats(self, stats: PlannerStats, stamp, now_s: float, grid_stamp) -> None:
        """/paip/planner/stats with its header and the age of the cost map planned on."""
        stats.header.stamp, stats.header.frame_id = stamp, 'world'
        if grid_stamp is not None:
            stats.cost_map_age_s = now_s - (grid_stamp.sec + grid_stamp.nanosec * 1e-9)
        self.stats_pub.publish(stats)

    def _publish_intent(self, mode: int, object_id: int, reason: str, target, task,
                        stamp) -> None:
        """/paip/motion_intent: where the arm heads now (target) for which task target."""
        msg = MotionIntent(mode=mode, object_id=int(object_id), reason=reason)
        msg.header.stamp, msg.header.frame_id = stamp, 'world'
        msg.target = Point(x=float(target[0]), y=float(target[1]), z=self.p.ee_height_m)
        msg.task_target = Point(x=float(task[0]), y=float(task[1]), z=self.p.ee_height_m)
        self.intent_pub.publish(msg)

    def close(self) -> None:
        """Stop the worker before the node is destroyed (called by run_node)."""
        self.stop.set()
        self.wake.set()
        self.worker.join(timeout=self.JOIN_TIMEOUT_S)
