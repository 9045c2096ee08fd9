"""baseline_planner: the paper's two baselines (Fig. 7) as drop-ins for interactive_planner.

Same topics, action and messages as paip_planner's node, so the closed loop runs either:
subscribes /paip/cost_map, /paip/ee_odom, /paip/goal, /paip/objects; publishes /paip/plan (world,
at ee_height_m), /paip/planner/stats, /paip/motion_intent; serves the Reach action /paip/reach.
Parameter ``method`` picks the planner:

- ``model``: potential field on the cost map (apf.py), every object an obstacle, no pushing. A
  descent stuck in a local minimum publishes the partial path to the minimum (the classical
  APF behaviour: the arm goes there and stays) unless ``apf.follow_partial_path`` is false.
- ``simulation``: random B-spline candidates rolled out in a private PyBullet copy of the
  perceived scene (simulation_planner.py); expensive, so it replans at ``sim.replan_rate_hz``.

The ROS layer is interactive_planner's (paip_planner.planner_node_base): subscriptions store the
latest input, a node-clock timer (sim time) wakes a worker thread that plans and publishes, and
another judges the Reach goal (a coroutine) every 50 ms however slowly the planner replans, so
a long rollout blocks neither the inputs nor the judgement. A goal
inside an object (either method; both judge it on the operational cost map, the simulation
one also on the pool's footprints) is UNREACHABLE for a baseline and aborts Reach; so does
failing to plan for ``give_up_after_s`` of sim time in a row (0: never).
"""
from __future__ import annotations

import time

import numpy as np
from nav_msgs.msg import OccupancyGrid
from paip_msgs.msg import MotionIntent, ObjectArray, PlannerStats

from paip_bringup.baselines.apf import ApfConfig, ApfPlanner, obstacle_mask
from paip_bringup.baselines.rollout import PerceivedObject, RolloutConfig
from paip_bringup.baselines.simulation_planner import SimPlannerConfig, SimulationPlanner
from paip_bringup.node_main import run_node
from paip_bringup.params import ParamSpec
from paip_planner import grid_geometry as gg
from paip_planner.motion_intent import Intent
from paip_planner.planner_node_base import (ARM_REACH, EE_HEIGHT, REACH, THROTTLE_S,
                                            WORKSPACE, PlannerNodeBase)

MOTION, UNREACHABLE = MotionIntent.MOTION, MotionIntent.UNREACHABLE
PARAMS = (
    ParamSpec('method', 'model', 'Baseline: model (potential field, no pushing) or simulation '
              '(B-spline candidates checked by PyBullet rollouts).',
              choices=('model', 'simulation')),
    EE_HEIGHT,
    *WORKSPACE,
    *REACH,
    *ARM_REACH,
    ParamSpec('give_up_after_s', 20.0, 'Sim seconds of failed replans in a row after which '
              'the goal is declared unreachable (0: never).', min=0.0, max=3600.0),
    ParamSpec('seed', 0, 'Seed of the simulation planner candidates.', min=0, max=2**31 - 1),
    # model-based (potential field)
    ParamSpec('apf.replan_rate_hz', 10.0, 'Replans per second of sim time (model).',
              min=0.1, max=200.0),
    ParamSpec('apf.attractive_gain', 1.0, 'k_att of the attractive potential, per cell^2.',
              min=1e-6, max=1e6),
    ParamSpec('apf.quadratic_radius_m', 0.055, 'Quadratic attraction within, conic beyond, m.',
              min=0.0, max=10.0),
    ParamSpec('apf.repulsive_gain', 200.0, 'k_rep of the repulsive potential.',
              min=0.0, max=1e9),
    ParamSpec('apf.influence_distance_m', 0.033, 'rho0: obstacles repel within this, m.',
              min=0.001, max=1.0),
    ParamSpec('apf.goal_tolerance_m', 0.008, 'Descent success radius around the goal, m.',
              min=0.0, max=0.5),
    ParamSpec('apf.unknown_is_obstacle', False, 'Treat unknown (-1) cells as objects.'),
    ParamSpec('apf.border_is_obstacle', True, 'The map edge repels (cabinet walls).'),
    ParamSpec('apf.shortcut', True, 'String-pull the descent path where it stays clear.'),
    ParamSpec('apf.shortcut_clearance_m', 0.0055, 'Shortcuts keep this far from objects, m.',
              min=0.0, max=0.5),
    ParamSpec('apf.follow_partial_path', True, 'Publish the descent to a local minimum.'),
    # simulation-based (B-splines + PyBullet rollouts)
    ParamSpec('sim.replan_rate_hz', 1.0, 'Replans per second of sim time (simulation).',
              min=0.01, max=50.0),
    ParamSpec('sim.candidate_count', 8, 'Candidates per planning call (first: straight line).',
              min=1, max=200),
    ParamSpec('sim.via_count', 2, 'Random via points per candidate spline.', min=1, max=20),
    ParamSpec('sim.lateral_spread_m', 0.1, 'Std of the via points across the line, m.',
              min=0.0, max=1.0),
    ParamSpec('sim.path_spacing_m', 0.01, 'Point spacing of the published spline, m.',
              min=0.001, max=0.1),
    ParamSpec('sim.push_weight', 5.0, 'J = length + w * sum of pushed distances.',
              min=0.0, max=1e6),
    ParamSpec('sim.time_budget_s', 1.5, 'Sim time after which no more candidates start, s '
              '(a wall-clock cap at the measured sim-to-wall rate).',
              min=0.01, max=60.0),
    ParamSpec('sim.fail_if_goal_occupied', True, 'A goal inside a perceived object is '
              'unreachable (the paper: both baselines fail there).'),
    ParamSpec('sim.goal_occupancy_from', 'cost_map', 'What "inside a perceived object" is '
              'judged on: cost_map (an object cell of the operational cost map, or a pool '
              'footprint: the perception the model-based baseline has) or pool (the memory '
              "pool's footprints only, the touch hulls).", choices=('cost_map', 'pool')),
    ParamSpec('sim.reuse_last_path', True, 'Roll the last chosen path out first.'),
    ParamSpec('sim.time_step_s', 1.0 / 60.0, 'Physics step of the rollouts, s.',
              min=1e-4, max=0.1),
    ParamSpec('sim.solver_iterations', 10, 'Bullet solver iterations of the rollouts.',
              min=1, max=200),
    ParamSpec('sim.probe_radius_m', 0.03, 'Radius of the pushing probe (the arm), m.',
              min=0.001, max=0.2),
    ParamSpec('sim.probe_speed_m_s', 0.05, 'Probe speed along a candidate, m/s.',
              min=0.001, max=2.0),
    ParamSpec('sim.probe_max_force_n', 40.0, 'Largest pull of the probe constraint, N.',
              min=0.1, max=1000.0),
    ParamSpec('sim.force_limit_n', 15.0, 'A rollout contact force above this rejects it, N.',
              min=0.1, max=1000.0),
    ParamSpec('sim.inoperable_contact_n', 0.5, 'Contact with an inoperable object above '
              'this rejects a rollout, N.', min=0.0, max=1000.0),
    ParamSpec('sim.max_tracking_error_m', 0.03, 'Probe lag that counts as blocked, m.',
              min=0.001, max=1.0),
    ParamSpec('sim.grace_distance_m', 0.03, 'Violations ignored this close to the start, m.',
              min=0.0, max=1.0),
    ParamSpec('sim.settle_time_s', 0.5, 'Rollout time at the goal before measuring, s.',
              min=0.0, max=10.0),
    ParamSpec('sim.rollout_goal_tolerance_m', 0.01, 'Rollout must end this close, m.',
              min=0.0005, max=0.5),
    ParamSpec('sim.object_height_m', 0.20, 'Perceived footprints are extruded this high, m.',
              min=0.01, max=1.0),
    ParamSpec('sim.default_mass_kg', 0.5, 'Mass assumed for every perceived object, kg.',
              min=0.01, max=100.0),
    ParamSpec('sim.default_friction_n', 2.0, 'Friction force f assumed for unmodelled '
              'objects, N.', min=0.0, max=1000.0),
)


def perceived_from_msg(msg: ObjectArray) -> list[PerceivedObject]:
    """The memory pool as PerceivedObjects; objects with non-finite data are skipped."""
    out = []
    for o in msg.objects:
        points = np.array([[p.x, p.y] for p in o.footprint.points], dtype=float).reshape(-1, 2)
        if not len(points):
            points = np.array([[o.centroid.x, o.centroid.y]])
        theta = tuple(float(v) for v in o.theta)
        if not (np.all(np.isfinite(points)) and np.all(np.isfinite(theta))):
            continue
        out.append(PerceivedObject(int(o.id), points, int(o.state), theta, bool(o.operable)))
    return out


class BaselinePlannerNode(PlannerNodeBase):
    """The baseline planner node; planning happens in ``_work`` (see the module docstring).

    Inputs, the Reach judgement, the worker thread and the output messages are
    paip_planner.planner_node_base's (shared with interactive_planner).
    """

    WORKER_POLL_S = 0.5
    WAKE_ON_GOAL = True     # plan for a new goal at once, not at the next (slow) tick
    JOIN_TIMEOUT_S = 5.0

    def __init__(self):
        super().__init__('baseline_planner', PARAMS)
        self.v = vars(self.p)
        lo, hi = self.workspace_lo, self.workspace_hi
        self.method = self.p.method
        self.apf = ApfPlanner(self._apf_config()) if self.method == 'model' else None
        self.sim = (SimulationPlanner(self._sim_config(lo, hi), seed=self.p.seed)
                    if self.method == 'simulation' else None)
        self.grid_values: np.ndarray | None = None   # int OccupancyGrid values (rows = y)
        self.grid_cost: np.ndarray | None = None     # [0, 1] cost for the stats
        self.planned_version = -1                    # grid_version the APF has (worker)
        self.failing_since_s: float | None = None
        self._planned_task: np.ndarray | None = None
        rate = self.v['apf.replan_rate_hz'] if self.method == 'model' else self.v[
            'sim.replan_rate_hz']
        self._start(rate, 'baseline')
        self.get_logger().info(f'baseline planner: method {self.method}, {rate:g} Hz')

    # --- configuration -------------------------------------------------------------------
    def _apf_config(self) -> ApfConfig:
        v, res = self.v, self.frame.resolution_m
        return ApfConfig(attractive_gain=v['apf.attractive_gain'],
                         quadratic_radius=v['apf.quadratic_radius_m'] / res,
                         repulsive_gain=v['apf.repulsive_gain'],
                         influence_distance=v['apf.influence_distance_m'] / res,
                         goal_tolerance=v['apf.goal_tolerance_m'] / res,
                         unknown_is_obstacle=v['apf.unknown_is_obstacle'],
                         border_is_obstacle=v['apf.border_is_obstacle'],
                         shortcut=v['apf.shortcut'],
                         shortcut_clearance=v['apf.shortcut_clearance_m'] / res)

    def _sim_config(self, lo: np.ndarray, hi: np.ndarray) -> SimPlannerConfig:
        v = self.v
        rollout = RolloutConfig(
            time_step_s=v['sim.time_step_s'], solver_iterations=v['sim.solver_iterations'],
            probe_radius_m=v['sim.probe_radius_m'], probe_z_m=self.p.ee_height_m,
            probe_speed_m_s=v['sim.probe_speed_m_s'],
            probe_max_force_n=v['sim.probe_max_force_n'], force_limit_n=v['sim.force_limit_n'],
            inoperable_contact_n=v['sim.inoperable_contact_n'],
            max_tracking_error_m=v['sim.max_tracking_error_m'],
            grace_distance_m=v['sim.grace_distance_m'], settle_time_s=v['sim.settle_time_s'],
            goal_tolerance_m=v['sim.rollout_goal_tolerance_m'],
            object_height_m=v['sim.object_height_m'], default_mass_kg=v['sim.default_mass_kg'],
            default_friction_n=v['sim.default_friction_n'],
            workspace_min_xy=(float(lo[0]), float(lo[1])),
            workspace_max_xy=(float(hi[0]), float(hi[1])))
        return SimPlannerConfig(
            candidate_count=v['sim.candidate_count'], via_count=v['sim.via_count'],
            lateral_spread_m=v['sim.lateral_spread_m'], path_spacing_m=v['sim.path_spacing_m'],
            push_weight=v['sim.push_weight'], time_budget_s=v['sim.time_budget_s'],
            fail_if_goal_occupied=v['sim.fail_if_goal_occupied'],
            reuse_last_path=v['sim.reuse_last_path'], rollout=rollout)

    # --- inputs (executor thread): store the latest good value ----------------------------
    def _store_cost_map(self, msg: OccupancyGrid, cost: np.ndarray) -> None:
        n = self.p.grid_size
        values = np.asarray(msg.data, dtype=np.int16).reshape(n, n)
        with self.lock:
            self.grid_values, self.grid_cost, self.grid_stamp = values, cost, msg.header.stamp
            self.grid_version += 1

    def _objects_from_msg(self, msg: ObjectArray) -> list[PerceivedObject]:
        objects = perceived_from_msg(msg)
        if len(objects) < len(msg.objects):
            self._warn(f'{len(msg.objects) - len(objects)} pool object(s) with non-finite data '
                       'ignored')
        return objects

    # --- planning (worker thread) --------------------------------------------------------
    def _work(self, woke: bool) -> None:
        """Replan on a tick (or a new goal) once the inputs the method needs are known."""
        if not woke:
            return
        with self.lock:
            values, version_now = self.grid_values, self.grid_version
            ee, task, objects = self.ee_xy, self.task_target, list(self.objects)
            pool_received = self.pool_received
        if ee is None or task is None or (values is None and self._needs_cost_map()):
            return
        if self.method == 'simulation' and not pool_received:
            return  # rolling out before the first pool would plan through an empty scene
        if self.apf is not None and version_now != self.planned_version:
            self.apf.set_map(values)
            self.planned_version = version_now
        self._replan(ee, task, objects, values)

    def _replan(self, ee: np.ndarray, task: np.ndarray, objects: list[PerceivedObject],
                values: np.ndarray | None) -> None:
        t0 = time.perf_counter()
        if self._planned_task is None or not np.array_equal(self._planned_task, task):
            self.failing_since_s = None     # a new goal: its own give-up clock
            self._planned_task = task.copy()
        if self.method == 'model':
            path, success, reason, definitive = self._plan_model(ee, task)
        else:
            path, success, reason, definitive = self._plan_simulation(ee, task, objects, values)
        self.replans += 1
        now_s = self.get_clock().now().nanoseconds * 1e-9
        mode = MOTION
        if success:
            self.failing_since_s = None
        else:
            self.failures += 1
            if self.failing_since_s is None:
                self.failing_since_s = now_s
            give_up = self.p.give_up_after_s
            stuck_for = now_s - self.failing_since_s
            if definitive or (give_up > 0.0 and stuck_for >= give_up):
                mode = UNREACHABLE
                if not definitive:
                    reason = f'no path for {stuck_for:.1f} s: {reason}'
            self.get_logger().warn(f'replan failed: {reason}', throttle_duration_sec=THROTTLE_S)
        if path is None or len(path) == 0:
            path = ee[None, :]     # hold where the end effector is
        with self.lock:
            self.last_intent = Intent(mode, task.copy(), 0, reason)
        self._publish(path, success, reason, mode, task, time.perf_counter() - t0)

    def _plan_model(self, ee: np.ndarray, task: np.ndarray):
        """(world path or None, success, reason, definitive failure)."""
        result = self.apf.plan(self.frame.to_cells(ee), self.frame.to_cells(task))
        path = self.frame.to_world(result.path) if len(result.path) else None
        if not result.success and not self.v['apf.follow_partial_path']:
            path = None
        definitive = 'goal inside an object' in result.reason or 'goal outside' in result.reason
        return path, result.success, result.reason, definitive

    def _needs_cost_map(self) -> bool:
        return self.method == 'model' or (self.v['sim.fail_if_goal_occupied'] and
                                          self.v['sim.goal_occupancy_from'] == 'cost_map')

    def _goal_on_map_object(self, values: np.ndarray | None, task: np.ndarray) -> str:
        """Why the goal is refused on the cost map ('' when it is not), as the APF refuses it.

        Why the map and not only the pool: the pool's footprint of an object is the hull of
        where the skin touched it, so an object not yet touched all round (the usual case of a
        target hidden inside it) does not contain the goal, and the baseline pushed it away
        blindly; GridTopoNet's completion on the cost map shows it, and the model-based
        baseline refuses on that map. Both baselines now refuse on the same perception.
        """
        if values is None or self.v['sim.goal_occupancy_from'] != 'cost_map':
            return ''
        col, row = (int(np.floor(v)) for v in self.frame.to_cells(task))
        if not (0 <= row < values.shape[0] and 0 <= col < values.shape[1]):
            return ''
        if not obstacle_mask(values[row:row + 1, col:col + 1], False)[0, 0]:
            return ''
        return (f'goal inside an object on the cost map (cost {int(values[row, col])}): the '
                'simulation-based planner finds no feasible path')

    def _plan_simulation(self, ee: np.ndarray, task: np.ndarray,
                         objects: list[PerceivedObject], values: np.ndarray | None):
        """(world path or None, success, reason, definitive failure)."""
        if self.v['sim.fail_if_goal_occupied']:
            reason = self._goal_on_map_object(values, task)
            if reason:
                return None, False, reason, True
        result = self.sim.plan(ee, task, objects,
                               self.sim_rate.wall_budget_s(self.v['sim.time_budget_s']))
        self.get_logger().debug(f'simulation plan: {len(result.outcomes)} rollouts in '
                                f'{result.solve_time_s:.3f} s')
        definitive = 'goal inside' in result.reason or 'goal outside' in result.reason
        return (result.path if result.success else None, result.success, result.reason,
                definitive)

    def _publish(self, path: np.ndarray, success: bool, reason: str, mode: int,
                 task: np.ndarray, solve_time_s: float) -> None:
        now = self.get_clock().now()
        stamp = now.to_msg()
        self._publish_plan(path, stamp)
        now_s = now.nanoseconds * 1e-9
        rate_hz = self._count_replan(now_s)
        with self.lock:
            cost, grid_stamp = self.grid_cost, self.grid_stamp
        length_m = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
        op_cost = 0.0
        if cost is not None and len(path) > 1:
            op_cost = gg.path_length_and_cost(cost, self.frame.to_cells(path))[1] * \
                self.frame.resolution_m
        stats = PlannerStats(planner='apf' if self.method == 'model' else 'simulation_bspline',
                             solved=bool(len(path) > 1), exact=bool(success),
                             reused_last_path=False, solve_time_s=solve_time_s,
                             path_length_m=length_m, path_operational_cost=op_cost,
                             replans=self.replans, failures=self.failures,
                             replan_rate_hz=rate_hz,
                             failure_reason='' if success else reason)
        self._publish_stats(stats, stamp, now_s, grid_stamp)
        self._publish_intent(mode, 0, reason or 'heading for the goal', task, task, stamp)

    def close(self) -> None:
        """Stop the worker and release the private simulation (called by run_node)."""
        super().close()
        if self.sim is not None:
            self.sim.close()


def main(args=None) -> int:
    """Entry point of ``ros2 run paip_bringup baseline_planner``."""
    return run_node(BaselinePlannerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
