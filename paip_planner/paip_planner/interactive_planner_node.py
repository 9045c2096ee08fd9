"""interactive_planner: replans at 50 Hz (sim time) on the operational cost map (thin ROS layer).

Subscriptions only store the latest input; a timer on the node clock (so /clock when
use_sim_time is true) wakes a worker thread that plans with planning_core and publishes
/paip/plan, /paip/planner/stats and /paip/motion_intent. Planning therefore never blocks the
executor: subscriptions and the Reach action keep flowing while OMPL runs. The Reach goal is a
coroutine awaiting a future a 50 Hz timer completes once it is judged (planner_node_base), so a
single-threaded executor suffices (one Python thread fewer competing for the GIL than a
multi-threaded one). A tick that arrives
while a replan is still running is merged into the next one (the rate stat shows it); a new cost
map wakes the worker at once, so map-to-plan latency does not wait for the next tick.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
from nav_msgs.msg import OccupancyGrid
from paip_msgs.msg import ObjectArray, PlannerStats

from paip_bringup.node_main import run_node
from paip_bringup.params import ParameterError, ParamSpec
from paip_control.arm_params import arm_body_shadow_from_params
from paip_perception.geometry import convex_hull
from paip_planner import grid_geometry as gg
from paip_planner.motion_intent import (MODE_NAMES, MOTION, PERCEPTION, UNREACHABLE, Intent,
                                        MotionIntention, StagingConfig)
from paip_planner.planner_node_base import (ARM_REACH, EE_HEIGHT, REACH, THROTTLE_S,
                                            WORKSPACE, PlannerNodeBase)
from paip_planner.planning_core import Commitment, GridPlanner, choose_path, seed_ompl
from paip_planner.push_direction import OccupancyView, unit
from paip_planner.polygons import cells_inside
from paip_planner.progress import NoGoMarks, ProgressChecker, SideStep, point_ahead
from paip_planner.ros_convert import pool_from_msg

PARAMS = (
    ParamSpec('replan_rate_hz', 50.0, 'Replans per second of node-clock (sim) time.',
              min=1.0, max=200.0),
    ParamSpec('time_limit_s', 0.012,
              'Time budget of one replan, sim s; the search stops at this over the measured '
              'sim-to-wall rate of the last second (sim_rate.py) at the latest.',
              min=0.001, max=1.0),
    ParamSpec('search_iterations', 600,
              'RRT-Connect iterations of one replan, both tiers together (the free tier gets '
              '40 %), so that plans depend on the map and the seed, not on the load; '
              '0: time_limit_s alone.', min=0, max=10**7),
    ParamSpec('range_cells', 10.0, 'RRT-Connect extension length, cells.', min=0.5, max=1000.0),
    ParamSpec('cost_weight', 10.0, 'w in J = length + w * integral of operational cost.',
              min=0.0, max=1000.0),
    ParamSpec('free_first', True, 'Plan through free cells first, operable cells when needed.'),
    ParamSpec('unknown_cost', 0.0, 'Cost given to unknown (-1) cells.', min=0.0, max=0.999),
    EE_HEIGHT,
    *WORKSPACE,
    *REACH,
    *ARM_REACH,
    ParamSpec('t_conf', 0.5, 'Tr(P) at or below which an object counts as modelled.',
              min=0.0, max=1e9),
    ParamSpec('footprint_margin_m', 0.005, 'An object lies on the path within this distance, m.',
              min=0.0, max=0.1),
    ParamSpec('perception_timeout_s', 15.0,
              'Sim seconds one object may be perceived before its estimate is used as it is.',
              min=0.1, max=1e6),
    ParamSpec('perception_push_max_m', 0.0,
              'A perception push ends once the object has moved this far (its estimate is then '
              'used as it is), m; 0 (the default): only at T_conf or perception_timeout_s.',
              min=0.0, max=1.0),
    ParamSpec('perception_stall_s', 4.0,
              'With the wrist at the perceived object, sim seconds over which Tr(P) must fall '
              'by perception_stall_gain, or its estimate is used as it is (force without '
              'motion, or an object not where the pool has it); 0: off.', min=0.0, max=1e6),
    ParamSpec('perception_stall_gain', 0.2,
              'Fraction by which Tr(P) must fall over perception_stall_s.', min=0.0, max=1.0),
    ParamSpec('perception_reach_m', 0.07,
              'The wrist counts as at the perceived object within this distance of its '
              'footprint (the control point; the wrist radius is about 0.055), m.',
              min=0.0, max=0.5),
    ParamSpec('inflation_radius_m', 0.03,
              'Cells this close to an inoperable cell cost at least inflation_cost (the wrist '
              'around the planned point), m; 0: off.', min=0.0, max=0.2),
    ParamSpec('inflation_cost', 0.9, 'Cost of inflated cells (below 1: still traversable).',
              min=0.0, max=0.999),
    ParamSpec('progress_movement_m', 0.02,
              'Heading for the task target, the arm must move this far within '
              'progress_time_allowance_s, m.', min=0.001, max=1.0),
    ParamSpec('progress_time_allowance_s', 8.0,
              'Sim seconds without progress after which the path just ahead is marked no-go '
              '(0: never).', min=0.0, max=1e6),
    ParamSpec('nogo_ahead_m', 0.03, 'How far ahead of the held arm the no-go mark is laid, m.',
              min=0.0, max=0.5),
    ParamSpec('nogo_radius_m', 0.02, 'Radius of a no-go mark, m.', min=0.001, max=0.5),
    ParamSpec('side_step_m', 0.04,
              'Held beside the task target (no progress for progress_time_allowance_s, no jam '
              'recovery push), head for a point this far to one side of the target, square to '
              'the way the arm pressed, then for the target again (progress.SideStep; '
              'side_steps turns it on), m.', min=0.005, max=0.2),
    ParamSpec('side_step_s', 3.0,
              'Sim seconds a side step heads for its side point before the target again.',
              min=0.1, max=60.0),
    ParamSpec('side_steps', 0,
              'Side steps per task target, sides alternating; 0 (the default): off, the arm '
              'presses on. Off: on the 18 E3 cabinets that time out it solved 1 of the 10 it '
              'acted in, and E3 seeds 0 to 5 with 4 gave 56 of 60 against 57 '
              '(docs/results/e3_side_step_df79364).', min=0, max=100),
    ParamSpec('switch_improvement', 0.1,
              'A fresh plan replaces the rest of the one being followed only when its cost J is '
              'lower by this fraction (0: always take the fresh plan).', min=0.0, max=1.0),
    ParamSpec('unreachable_confirm_s', 3.0,
              'Sim seconds a map-based proof that the task target is unreachable must hold '
              'before the goal is given up; meanwhile the arm approaches it.',
              min=0.0, max=1e6),
    ParamSpec('push_staging', False,
              'Re-aim a push that has no room the way the arm comes: go round the object and '
              'push it along a direction with room (push_direction.py). Off: measured no gain '
              'in E3 (52 of 60 either way) and 13 to 30 s longer episodes where it acted; '
              'again on 2026-12-24, 108 of 120 against 114 (seeds 0 to 11).'),
    ParamSpec('host_push_staging', False,
              'push_staging for the task target\'s host objects alone (those within '
              'wrist_radius_m of it): their clearing push is re-aimed, and their perception '
              'push becomes that clearing push, so that perceiving them does not carry them '
              'onto the back wall first. Implied by push_staging. Off: E3 on 2026-12-24 gave '
              '103 of 120 with it against 107 (seeds 0 to 5 and 12 to 17); 21 of the 27 '
              'cabinets one sideways push clears against 19, but fewer of those that need '
              'more than one push (docs/results/e3_wall_cabinets).'),
    ParamSpec('host_push_after_perception', False,
              'Re-aim the clearing push of the task target\'s host objects (those within '
              'wrist_radius_m of it) once they are perceived, not before: their perception push '
              'goes the way the arm comes, and ends, with the wrist at the host, once the cost '
              'map shows less than perception_room_margin_m of room ahead of it, before it '
              'jams on the back wall (MotionIntention._host_room_left).'),
    ParamSpec('perception_room_margin_m', 0.01,
              'With host_push_after_perception, a host\'s perception push ends once less than '
              'this free translation is left ahead of it on the cost map, m.',
              min=0.0, max=0.2),
    ParamSpec('jam_recovery', False,
              'When the arm is held beside the task target (no progress for '
              'progress_time_allowance_s) or the object holding the target is found inoperable '
              'under its push, go round that object once and push it along a direction at '
              'least 60 degrees from the jammed one, straight through the task target and '
              'ending there (MotionIntention.recover_jam). Off: on the E3 cabinets it was aimed '
              'at it acted as designed but solved none, and the full E3 sweep with it on gave '
              '56 of 60, no gain (README, run 14). Its log says why it found no push.'),
    ParamSpec('inoperable_host_recovery', True,
              'When the object holding the task target is found inoperable under the arm\'s '
              'push by friction alone (a stall or blocked verdict: a jam looks the same), go '
              'round it once and push it along a direction at least 60 degrees from that push, '
              'through the task target, before giving the target up (the half of jam_recovery '
              'that acts only where the task would otherwise end UNREACHABLE; implied by '
              'jam_recovery). Off: UNREACHABLE at once, as before 2026-12-25.'),
    ParamSpec('theta_max', [400.0, 400.0, 20.0],
              'Interaction limit [k N/m, c N s/m, f N]; must match paip_perception. Jam '
              'recovery pushes an inoperable object again only when its friction alone reaches '
              'the limit.'),
    ParamSpec('push_clearance_m', 0.06,
              'Staging point this far behind the pushed object (clear of the wrist), m.',
              min=0.0, max=0.3),
    ParamSpec('object_min_depth_m', 0.05,
              'Going round an object to a staging point, its footprint counts as at least '
              'this deep along the arm\'s way (the skin often senses only the front face), '
              'm; 0: the footprint as sensed.',
              min=0.0, max=0.3),
    ParamSpec('body_shadow_height_m', 0.0,
              'With a re-aiming mode on, the way round an object to a staging point keeps the '
              'arm\'s body from the shelf up to this height off the object, not only the '
              'wrist: the links above the wrist stand 8 to 10 cm out of it at the height of '
              'the objects (paip_control.reachability, ArmClearance.body_shadow), m; 0: the '
              'wrist alone; 0.24: the tallest E3 object. Off: with host_push_staging, 19 of '
              'the 27 E3 cabinets one sideways push clears against 21 without it '
              '(docs/results/e3_wall_cabinets).',
              min=0.0, max=1.0),
    ParamSpec('perception_push_m', 0.04,
              'Free translation a perception push needs beyond the object, m.',
              min=0.0, max=0.3),
    ParamSpec('wrist_radius_m', 0.055,
              'Wrist radius at the end effector: an object holding the task target must move '
              'this far past it, m.', min=0.0, max=0.3),
    ParamSpec('staging_tolerance_m', 0.015, 'Staging point reached within this distance, m.',
              min=0.001, max=0.2),
    ParamSpec('staging_timeout_s', 8.0,
              'Sim seconds to reach a staging point before pushing from where the arm is.',
              min=0.0, max=1e6),
    ParamSpec('seed', 0, "Seed of OMPL's sampling and of the planner optimiser.", min=0,
              max=2**31 - 2),
)


# a push leg deflected off its line heads back to it this far ahead of the arm, m
PUSH_LEAD_M = 0.02

# cost of an inoperable object's cells on a jam-recovery push through it: passable, and the
# dearest of the operable tier, so the push leg goes the shortest way across it
THROUGH_COST = 0.95


class InteractivePlannerNode(PlannerNodeBase):
    """The planner node; all planning happens in ``_work`` (see the module docstring).

    Inputs, the Reach server, the worker thread and the output messages are
    planner_node_base's (shared with the baseline planners).
    """

    def __init__(self):
        super().__init__('interactive_planner', PARAMS)
        seed_ompl(self.p.seed)
        self.planner = GridPlanner.from_params(self.p, self.frame.resolution_m)
        self.commitment = (Commitment(self.p.cost_weight, self.p.switch_improvement)
                           if self.p.switch_improvement > 0.0 else None)
        self.intention = MotionIntention(self.p.t_conf, self.p.footprint_margin_m,
                                         self.p.perception_timeout_s,
                                         self.p.unreachable_confirm_s, self._staging_config(),
                                         self.p.perception_push_max_m,
                                         self.p.perception_stall_s,
                                         self.p.perception_stall_gain,
                                         self.p.perception_reach_m)
        self.progress = ProgressChecker(self.p.progress_movement_m,
                                        self.p.progress_time_allowance_s)
        self.nogo = NoGoMarks(self.p.nogo_radius_m / self.frame.resolution_m)
        self.side_step = SideStep(self.p.side_step_m, self.p.side_step_s, self.p.side_steps)
        self._nogo_task: np.ndarray | None = None
        self.grid: np.ndarray | None = None
        self.occupied: np.ndarray | None = None   # cost map cells above 0 (push re-aiming)
        self.planned_version = (-1, -1)            # (grid_version, no-go version) planned on
        self.last_path: np.ndarray | None = None   # cell coordinates
        self._start(self.p.replan_rate_hz, 'planner')

    def _staging_config(self) -> StagingConfig | None:
        if not (self.p.push_staging or self.p.host_push_staging
                or self.p.host_push_after_perception or self.p.jam_recovery
                or self.p.inoperable_host_recovery):
            return None
        try:
            return StagingConfig.from_params(self.p, self.workspace_lo, self.workspace_hi,
                                             self._body_shadow())
        except ValueError as error:
            raise ParameterError(str(error)) from None

    def _body_shadow(self) -> np.ndarray | None:
        """The arm's body below body_shadow_height_m around the control point, measured once."""
        if self.p.body_shadow_height_m <= 0.0:
            return None
        shadow = convex_hull(arm_body_shadow_from_params(self.p, self.p.body_shadow_height_m))
        if len(shadow) < 3:   # no sample in reach: an arm that cannot stand in the cabinet
            self.get_logger().warn(
                'arm body: no posture in reach at the sample points; the way round an object '
                'keeps the wrist alone off it (body_shadow_height_m ignored)')
            return None
        lo, hi = shadow.min(axis=0) * 100.0, shadow.max(axis=0) * 100.0
        self.get_logger().info(
            f'arm body below {self.p.body_shadow_height_m:.2f} m: x {lo[0]:+.1f} to '
            f'{hi[0]:+.1f} cm, y {lo[1]:+.1f} to {hi[1]:+.1f} cm around the control point; '
            'the way round an object to a staging point keeps all of it off the object')
        return shadow

    # --- inputs (executor thread): store the latest good value ----------------------------
    def _unknown_cost(self) -> float:
        return self.p.unknown_cost

    def _store_cost_map(self, msg: OccupancyGrid, cost: np.ndarray) -> None:
        # what the map holds, without the arm reach layer: objects may be pushed where the arm
        # cannot go (only push re-aiming reads it)
        occupied = (np.asarray(msg.data, dtype=np.int16).reshape(cost.shape) > 0
                    if self.intention.staging is not None else None)
        with self.lock:
            self.grid, self.grid_stamp, self.occupied = cost, msg.header.stamp, occupied
            self.grid_version += 1
        self.wake.set()  # a new map is planned on at once, not at the next tick

    def _objects_from_msg(self, msg: ObjectArray) -> list:
        return pool_from_msg(msg)

    # --- planning (worker thread) --------------------------------------------------------
    def _work(self, woke: bool) -> None:
        """Replan on a tick (or a new map) once map, end effector and goal are known."""
        with self.lock:
            grid, grid_version, grid_stamp = self.grid, self.grid_version, self.grid_stamp
            ee, task, objects, occupied = self.ee_xy, self.task_target, self.objects, \
                self.occupied
        if woke and grid is not None and ee is not None and task is not None:
            if self._nogo_task is None or not np.array_equal(self._nogo_task, task):
                self._nogo_task = task.copy()   # marks belong to one task target
                self.nogo.clear()
                self.progress.reset()
                self.side_step.reset()
            t0 = time.perf_counter()
            now_s = self.get_clock().now().nanoseconds * 1e-9
            if self.planner.cost is None:   # the intent judges staging points on a map
                self.planner.set_map(self.nogo.apply(grid))
            intent = self._side_stepped(self._intent(ee, task, objects, now_s, occupied), ee,
                                        now_s)
            version = (grid_version, self.nogo.version, intent.avoid is not None,
                       intent.through is not None, self.intention.staging_version)
            if version != self.planned_version or self.planner.cost is None:
                self.planner.set_map(self._planning_grid(grid, intent))
                self.planned_version = version
            self._replan(intent, ee, task, grid_stamp, now_s, t0)

    def _intent(self, ee: np.ndarray, task: np.ndarray, objects, now_s: float,
                occupied: np.ndarray | None) -> Intent:
        """The motion intent of this cycle; staging points must be reachable on the last map."""
        world_path = (self.frame.to_world(self.last_path) if self.last_path is not None
                      else np.zeros((0, 2)))
        start = self.frame.to_cells(ee)

        def staging_ok(xy: np.ndarray) -> bool:
            return (self.planner.cost is not None
                    and self.planner.reachable(self.planner.nearest_traversable(start),
                                               self.frame.to_cells(xy)))
        view = (OccupancyView(occupied, self.frame.origin, self.frame.resolution_m)
                if occupied is not None else None)
        return self.intention.update(task, world_path, objects, ee, now_s, staging_ok, view)

    def _planning_grid(self, grid: np.ndarray, intent: Intent) -> np.ndarray:
        """The planner's copy of the map: no-go marks and the footprints a push changes.

        The object to go round while staging (cost 1), and the inoperable object a jam-recovery
        push crosses (THROUGH_COST).
        """
        planning = self.nogo.apply(grid)
        for footprint, cost in ((intent.avoid, 1.0), (intent.through, THROUGH_COST)):
            if footprint is None:
                continue
            inside = cells_inside(self.frame.to_cells(footprint), planning.shape)
            planning = planning.copy() if planning is grid else planning
            planning[inside] = cost
        return planning

    def _replan(self, intent: Intent, ee: np.ndarray, task: np.ndarray, grid_stamp,
                now_s: float, t0: float) -> None:
        ee_cells = self.frame.to_cells(ee)
        start = self.planner.nearest_traversable(ee_cells)
        result = None
        if intent.mode != UNREACHABLE:
            goal = self.frame.to_cells(intent.target)
            if intent.mode == PERCEPTION:
                goal = self.planner.nearest_traversable(goal)
            result = self._plan_push_line(intent, ee, start, goal)
            if result is None or not result.success:
                result = self.planner.plan(start, goal, self._time_limit_s())
            intent = self.intention.planner_verdict(
                intent, '' if result.success else result.reason, now_s)
            if intent.approach:
                result = self._plan_approach(start, goal)
            if result.success and not np.array_equal(start, ee_cells):
                # the end effector is outside the map (arriving at the cabinet) or in a cell
                # marked inoperable (it is in contact there): first move to the planned start
                result.path = np.vstack([ee_cells, result.path])
        self._check_progress(intent, ee, now_s)
        self.replans += 1
        path, reused = choose_path(result, self.last_path, self.planner.cost,
                                   allow_reuse=intent.mode != UNREACHABLE,
                                   commitment=self.commitment)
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

    def _check_progress(self, intent: Intent, ee: np.ndarray, now_s: float) -> None:
        """Mark the path ahead no-go when the arm has been held on it (progress.py)."""
        if intent.mode != MOTION or self.p.progress_time_allowance_s <= 0.0:
            self.progress.reset()   # perceiving is pressing on purpose
            return
        if self.progress.check(ee, now_s) or self.last_path is None or len(self.last_path) < 2:
            return
        ee_cells = self.frame.to_cells(ee)
        mark = point_ahead(self.last_path, ee_cells,
                           self.p.nogo_ahead_m / self.frame.resolution_m)
        if self.nogo.covers(mark, self.frame.to_cells(self._nogo_task)):
            # held right beside the target: a mark there would make the target itself no-go
            # and end the task (E3 objects_10 seed 0: unreachable, 1.4 cm from the target);
            # the object in the way has jammed: push it another way, else press on and let
            # the episode budget decide
            if self._recover_jam(ee, now_s) or self._step_aside(ee, now_s):
                return
            note = f' ({self.intention.jam_note})' if self.p.jam_recovery else ''
            self.get_logger().warn(
                f'no progress for {self.p.progress_time_allowance_s:.0f} s beside the task '
                f'target: pressing on, no mark{note}', throttle_duration_sec=THROTTLE_S)
            return
        self.nogo.add(mark)
        self.last_path = None
        xy = self.frame.to_world(mark[None, :])[0]
        self.get_logger().warn(
            f'no progress for {self.p.progress_time_allowance_s:.0f} s: the path ahead at '
            f'({xy[0]:.3f}, {xy[1]:.3f}) is marked no-go ({len(self.nogo.centres)} marks)')

    def _recover_jam(self, ee: np.ndarray, now_s: float) -> bool:
        """Re-aim the push that got held beside the task target; True when one was chosen."""
        pressing = unit(self._nogo_task - ee)
        plan = self.intention.recover_jam(pressing, now_s) if pressing is not None else None
        if plan is None:
            return False
        self.last_path = None
        d = plan.direction
        self.get_logger().warn(
            f'no progress for {self.p.progress_time_allowance_s:.0f} s beside the task target: '
            f'object {plan.object_id} jammed along ({pressing[0]:.2f}, {pressing[1]:.2f}); '
            f'going round to push it along ({d[0]:.2f}, {d[1]:.2f}), '
            f'{plan.room_m * 100:.1f} cm of room there')
        return True

    def _step_aside(self, ee: np.ndarray, now_s: float) -> bool:
        """Start a side step beside the held task target (SideStep); True when one began."""
        if self.planner.cost is None:
            return False
        start = self.frame.to_cells(ee)

        def freer(a: np.ndarray, b: np.ndarray) -> bool:
            return (gg.segment_cost(self.planner.cost, start, self.frame.to_cells(a))[1]
                    < gg.segment_cost(self.planner.cost, start, self.frame.to_cells(b))[1])

        def allowed(xy: np.ndarray) -> bool:
            return self.planner.reachable(self.planner.nearest_traversable(start),
                                          self.frame.to_cells(xy))
        goal = self.side_step.start(ee, self._nogo_task, now_s, freer, allowed)
        if goal is None:
            return False
        self.last_path = None
        self.get_logger().warn(
            f'no progress for {self.p.progress_time_allowance_s:.0f} s beside the task target: '
            f'stepping aside to ({goal[0]:.3f}, {goal[1]:.3f}), then at the target again '
            f'(step {self.side_step.steps} of {self.p.side_steps})')
        return True

    def _side_stepped(self, intent: Intent, ee: np.ndarray, now_s: float) -> Intent:
        """The intent with a side step's point for the task target while the step is on.

        Only a motion to the task target is turned aside: perceiving an object, a staging point
        or a push leg keep theirs.
        """
        if intent.mode != MOTION or intent.staging or not self.side_step.active(ee, now_s):
            return intent
        goal = self.side_step.goal
        return replace(intent, target=goal.copy(), approach=False,
                       reason=f'held beside the task target: stepping aside to '
                              f'({goal[0]:.3f}, {goal[1]:.3f})')

    def _time_limit_s(self) -> float:
        """The wall-clock cap of one replan: time_limit_s of sim time at the measured rate."""
        if self.p.search_iterations:
            return self.sim_rate.wall_cap_s(self.p.time_limit_s)
        return self.sim_rate.wall_budget_s(self.p.time_limit_s)

    def _plan_push_line(self, intent: Intent, ee: np.ndarray, start: np.ndarray,
                        goal: np.ndarray):
        """A jam recovery's push leg: back onto its line PUSH_LEAD_M ahead, then along it."""
        if intent.push_line_from is None:
            return None
        line = np.array([intent.push_line_from, intent.target])
        via = self.frame.to_cells(point_ahead(line, ee, PUSH_LEAD_M))
        close = np.linalg.norm(via - start) < 0.5 or np.linalg.norm(via - goal) < 0.5
        return self.planner.plan_straight(start, goal, None if close else via)

    def _plan_approach(self, start: np.ndarray, goal: np.ndarray):
        """A plan to the reachable cell nearest an unreachable goal (its failure otherwise)."""
        near = self.planner.nearest_reachable(start, goal)
        if near is None:
            return self.planner.plan(start, goal, self._time_limit_s())
        return self.planner.plan(start, near, self._time_limit_s())

    def _publish(self, path_cells: np.ndarray, result, reused: bool, intent: Intent,
                 task: np.ndarray, grid_stamp, solve_time_s: float) -> None:
        now = self.get_clock().now()
        stamp = now.to_msg()
        self._publish_plan(self.frame.to_world(path_cells), stamp)
        now_s = now.nanoseconds * 1e-9
        rate_hz = self._count_replan(now_s)
        length, op_cost = gg.path_length_and_cost(self.planner.cost, path_cells)
        res = self.frame.resolution_m
        stats = PlannerStats(planner='rrtconnect', solved=bool(len(path_cells) > 1),
                             exact=bool(result is not None and result.success),
                             reused_last_path=reused, solve_time_s=solve_time_s,
                             path_length_m=length * res, path_operational_cost=op_cost * res,
                             replans=self.replans, failures=self.failures,
                             replan_rate_hz=rate_hz,
                             failure_reason='' if result is not None and result.success else (
                                 result.reason if result is not None else intent.reason))
        self._publish_stats(stats, stamp, now_s, grid_stamp)
        self._publish_intent(intent.mode, intent.object_id, intent.reason, intent.target, task,
                             stamp)
        for note in self.intention.take_notes():
            self.get_logger().info(note)
        kind = (intent.mode, intent.object_id, intent.staging)
        if kind != getattr(self, '_logged_kind', None):   # a new intent, not a new cycle of it
            self._logged_kind = kind
            self.get_logger().info(f'intent {MODE_NAMES[intent.mode]}: {intent.reason}')


def main(args=None) -> int:
    """Entry point of ``ros2 run paip_planner interactive_planner``."""
    return run_node(InteractivePlannerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
