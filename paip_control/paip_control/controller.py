"""One control cycle of the impedance controller, without ROS: state in, torque out.

The node feeds this object joint states, plans and tactile readings with their (sim) times and
publishes what ``update`` returns. Keeping the whole cycle here lets the tests drive it from an
in-process PyBullet arm and the benchmark time it alone.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from paip_control.body_guard import BodyGuard, BodyRepulsion
from paip_control.impedance import (
    Command, ImpedanceGains, Target, compute_torque, tool_tilt_of, yaw_of_down_rotation,
)
from paip_control.kinematics import ArmModel
from paip_control.path_follower import PathFollower
from paip_control.safety import (
    NO_CONTACT, Contact, ContactSupervisor, ControlState, SafetyConfig,
)

MAX_CYCLE_DT_S = 0.05
JUMP_RAD = 0.1               # a joint moving more than this between two states: a reset
MAX_JOINT_SPEED_RAD_S = 10.0  # the URDF's joint velocity limit
TILT_TRIGGERS = ('always', 'contact_ahead', 'held_ahead')
# A contact is ahead of the wrist (or behind it) when the skin's normal, from the object into
# the skin, points back along -y (or along +y) within 60 degrees.
CONTACT_SIDE_COS = 0.5
# held_ahead: the control point closing on the plan's end slower than this counts as held, m/s.
HELD_SPEED_M_S = 0.005


@dataclass
class ControllerConfig:
    """Everything the cycle needs besides the arm model."""

    q_home: np.ndarray
    ee_height_m: float = 0.10
    tool_tilt_rad: float = 0.0   # impedance.tool_rotation
    tool_tilt_rate_rad_s: float = 0.2   # the commanded tilt moves to its goal this fast
    tool_tilt_trigger: str = 'always'   # TILT_TRIGGERS; ImpedanceController._tilt_goal
    tool_tilt_contact_n: float = 2.0    # skin force that counts as a contact for the trigger
    tool_tilt_held_s: float = 1.0       # held_ahead: held this long pressing ahead, then tilt
    speed_m_s: float = 0.05
    accel_m_s2: float = 0.25
    plan_timeout_s: float = 1.0
    tactile_timeout_s: float = 0.5
    compensate_coriolis: bool = True
    runaway_speed_rad_s: float = 2.0
    resume_speed_rad_s: float = 0.2
    end_tolerance_m: float = 0.002
    end_press_rate_m_s: float = 0.01
    end_press_limit_m: float = 0.05
    body_yield_distance_m: float = 0.01   # ImpedanceController._body_yields (0: never)
    body_press_scaling: bool = True       # ImpedanceController._planar_force_limit_n
    gains: ImpedanceGains = field(default_factory=ImpedanceGains)
    safety: SafetyConfig = field(default_factory=SafetyConfig)


@dataclass(frozen=True)
class CycleResult:
    """The torque of one cycle and what the diagnostics report about it."""

    command: Command | None    # None: publish nothing (STOPPED)
    state: ControlState
    reason: str
    reference: np.ndarray      # (3,) m
    position: np.ndarray       # (3,) control point, m
    tracking_error_m: float    # |x_d - x| in the shelf plane
    force_n: float
    body_clearance_m: float = float('inf')   # arm to cabinet, within the guard's reach
    body_guard_force_n: float = 0.0          # the guard's repulsion this cycle, N
    body_yield: bool = False                 # the task yields to the guard (_body_yields)


def order_joint_state(names: Sequence[str], positions: Sequence[float],
                      velocities: Sequence[float], model_names: Sequence[str]
                      ) -> tuple[np.ndarray, np.ndarray, list[int]] | str:
    """Map a JointState onto the model's joint order, or say why it cannot be used.

    Returns (q, qd, index of each model joint in the message) or an error text. A message with
    no names is accepted when it has exactly the model's number of joints (model order).
    """
    n = len(model_names)
    if len(names) == 0:
        index = list(range(n))
        if len(positions) != n:
            return f'{len(positions)} positions and no names; expected {n}'
    else:
        where = {name: i for i, name in enumerate(names)}
        missing = [name for name in model_names if name not in where]
        if missing:
            return f'joints missing from the message: {missing}'
        index = [where[name] for name in model_names]
        if len(positions) != len(names):
            return f'{len(positions)} positions for {len(names)} names'
    if len(velocities) != len(positions):
        return f'{len(velocities)} velocities for {len(positions)} positions'
    q = np.asarray(positions, dtype=float)[index]
    qd = np.asarray(velocities, dtype=float)[index]
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        return 'joint positions or velocities are not finite'
    return q, qd, index


class ImpedanceController:
    """Path following + contact supervision + the impedance law, one call per joint state."""

    def __init__(self, model: ArmModel, config: ControllerConfig,
                 guard: BodyGuard | None = None) -> None:
        """``guard`` (built on the same model) keeps the arm's body off the cabinet."""
        if guard is not None and guard.model is not model:
            raise ValueError('the body guard must measure the controller\'s own arm model')
        if len(config.q_home) != model.dof:
            raise ValueError(f'q_home has {len(config.q_home)} joints; the arm has {model.dof}')
        self.model = model
        self.config = config
        self.guard = guard
        self.follower = PathFollower(config.speed_m_s, config.accel_m_s2)
        self.supervisor = ContactSupervisor(config.safety)
        # Anti-windup: a reference further ahead than this only stores spring energy that
        # the clamp does not let through; it would be released at once when the arm slips.
        gains = config.gains
        self.lead_limit_m = gains.max_planar_force_n / float(np.min(gains.stiffness_n_m[:2]))
        _, rot_home = model.pose(config.q_home)
        self.yaw_rad = yaw_of_down_rotation(rot_home)
        self._pending_plan: np.ndarray | None = None
        self._plan_time_s: float | None = None
        self._contact = NO_CONTACT
        self._contact_time_s: float | None = None
        self._last_time_s: float | None = None
        self._last_q: np.ndarray | None = None
        self._runaway = False
        self._press_m = 0.0
        self._press_goal: np.ndarray | None = None
        self._tilt_rad: float | None = None   # commanded tilt (None: take the arm's own)
        self._tilted = False   # contact_ahead: an object met ahead of the wrist, none since behind
        self._held_s = 0.0     # held_ahead: sim time held pressing on past the plan's end
        self._yielding = False   # the arm's body too near the cabinet: the task waits
        if config.tool_tilt_trigger not in TILT_TRIGGERS:
            raise ValueError(f'tool_tilt_trigger must be one of {TILT_TRIGGERS}')

    def set_plan(self, points_xy: np.ndarray, now_s: float) -> None:
        """A new plan (N x 2 points in the shelf plane, N = 0 means stop) received at now_s."""
        points = np.asarray(points_xy, dtype=float).reshape(-1, 2)
        self._plan_time_s = now_s
        if self.follower.position is None:
            self._pending_plan = points
        else:
            self.follower.set_plan(points)

    def set_contact(self, contact: Contact, now_s: float) -> None:
        """The skin's strongest contact, read at now_s."""
        self._contact = contact
        self._contact_time_s = now_s

    def reset(self) -> None:
        """Forget the reference and the plan (the simulation was reset: time went back)."""
        self.follower = PathFollower(self.config.speed_m_s, self.config.accel_m_s2)
        self.supervisor = ContactSupervisor(self.config.safety)
        self._pending_plan = None
        self._plan_time_s = None
        self._contact = NO_CONTACT
        self._contact_time_s = None
        self._last_time_s = None
        self._last_q = None
        self._press_m = 0.0
        self._press_goal = None
        self._tilt_rad = None
        self._tilted = False
        self._held_s = 0.0
        self._yielding = False

    @property
    def tool_tilted(self) -> bool:
        """Whether the tilt trigger now asks for tool_tilt_rad (always: from the start)."""
        return self.config.tool_tilt_trigger == 'always' or self._tilted

    @property
    def commanded_tilt_rad(self) -> float:
        """The tilt commanded in the last cycle, slewed towards the trigger's goal, rad."""
        return 0.0 if self._tilt_rad is None else self._tilt_rad

    def _tilt_goal(self, contact: Contact, arm, dt_s: float) -> float:
        """The tilt to move to: tool_tilt_rad, or with contact_ahead only once it is needed.

        Why: tilted 10 degrees the wrist's front stays within 5.3 cm of the control point up to
        8 cm above it (6.7 cm tool down), which solved 5 of the 6 E3 cabinets where the front
        held the arm short of its target; but its back leans 2.5 cm further towards the
        entrance at the top, and the demo's water bottle behind the target then held the arm
        6.6 mm short in two of two runs (HISTORY, "The tool tilted 10 degrees"). So with
        contact_ahead the tool stays down until the skin meets an object ahead of the wrist,
        and is down again once it meets one behind (a new episode starts down too). That
        tilted at the first touch, 4.5 s into the demo, and lost as many E3 cabinets as it
        won (run 9). held_ahead waits for the case the tilt is for: the arm held (closing on
        the plan's end slower than HELD_SPEED_M_S) for tool_tilt_held_s while it presses on
        past that end against an object ahead, the jam a few millimetres short of a target
        (the bags of 11 s2 and 12 s1: 7 and 8 mm short at 17 to 18 N). Held is measured along
        the way to the end, not as the arm's speed: pressed on a jammed face the arm slides
        along it, and a bag of E3 14 s5 (2026-12-22) slid 4 mm to and fro at 9 mm/s, 2 to 3 cm
        short with link 6 on the object, so the trigger never saw a held second in 60 s.
        """
        cfg = self.config
        if cfg.tool_tilt_trigger == 'always':
            return cfg.tool_tilt_rad
        touching = contact.force_n >= cfg.tool_tilt_contact_n
        ahead = touching and contact.normal[1] < -CONTACT_SIDE_COS
        behind = touching and contact.normal[1] > CONTACT_SIDE_COS
        if cfg.tool_tilt_trigger == 'held_ahead':
            # the arm's speed (J qd) only here: the other triggers need none, every cycle
            held = (ahead and self._press_m > 0.0
                    and self._closing_speed_m_s(arm) < HELD_SPEED_M_S)
            self._held_s = self._held_s + dt_s if held else 0.0
            ahead = self._held_s >= cfg.tool_tilt_held_s
        if ahead:
            self._tilted = True
        elif behind:
            self._tilted = False
        return cfg.tool_tilt_rad if self._tilted else 0.0

    def _closing_speed_m_s(self, arm) -> float:
        """The control point's speed towards the goal it presses on past (negative: away)."""
        error = self._press_goal - arm.x[:2]
        distance = float(np.linalg.norm(error))
        if distance < 1e-9:
            return 0.0
        return float(arm.xd[:2] @ error) / distance

    def _slew_tilt(self, rot: np.ndarray, goal_rad: float, dt_s: float) -> float:
        """The tilt to command: from the arm's own towards goal_rad at a bounded rate.

        Why: the arm starts (and is reset) tool down, and a 10 degree step of the orientation
        target turns the light wrist joints past the runaway bound (2.1 to 2.5 rad/s measured
        at every E3 start of 5d05fd2: five runaway stops and lockstep time-outs each).
        """
        cfg = self.config
        if self._tilt_rad is None:
            self._tilt_rad = tool_tilt_of(rot)
        step = cfg.tool_tilt_rate_rad_s * dt_s
        self._tilt_rad += float(np.clip(goal_rad - self._tilt_rad, -step, step))
        return self._tilt_rad

    def _press_at_end(self, goal: np.ndarray, arm_xy: np.ndarray, dt_s: float,
                      speed_scale: float) -> np.ndarray:
        """The reference at the end of the plan: the goal, pressed past while the arm is short.

        Mid-path a blocked arm gets the full clamped push, since the reference runs ahead up
        to lead_limit_m; at the end of the plan the reference stops at the goal, so the push
        fell to K times the remaining error, and an object against the wrist held the arm
        1.5 cm short for 50 s with 4.5 N (E3 objects_6 seed 1). So while the arm is further
        than end_tolerance_m from the goal, the reference moves past the goal along the
        remaining error at end_press_rate_m_s (scaled by the contact supervisor's speed
        scale, so a rising force stops it), never beyond the same lead limit nor more than
        end_press_limit_m past the goal; within the tolerance, or for a new goal, it is the
        goal again. Why the second bound: past the goal is off the plan, where the planner
        has not checked the arm's reach, and with the 20 N clamp the lead limit is 6.7 cm (the
        elbow met the left wall at 165 N in E3 objects_12 seed 2 during a perception touch of
        an object beyond the border of the planners' arm reach layer).
        """
        cfg = self.config
        moved_goal = (self._press_goal is None
                      or np.linalg.norm(goal - self._press_goal) > cfg.end_tolerance_m)
        if moved_goal:
            self._press_goal, self._press_m = goal.copy(), 0.0
        error = goal - arm_xy
        distance = float(np.linalg.norm(error))
        if distance <= cfg.end_tolerance_m:
            self._press_m = 0.0
            return goal
        rate = cfg.end_press_rate_m_s * float(np.clip(speed_scale, 0.0, 1.0))
        grown = self._press_m + rate * dt_s
        self._press_m = min(grown, cfg.end_press_limit_m,
                            max(0.0, self.lead_limit_m - distance))
        return goal + error / distance * self._press_m

    def _body_yields(self, repulsion: BodyRepulsion | None) -> float | None:
        """The body's clearance when the task must yield to the body guard, else None.

        The guard's spring is clamped (15 N) so that it cannot fight the end effector's
        impedance harder than a push would; but a push held against objects can swing the
        elbow harder than that: a bag of E3 9 s5 (2026-12-22) pressed 26 N through the wrist
        and forearm while the elbow's clearance to the left wall shrank from 2 cm to 4 mm over
        7 s, the guard at its clamp, and then met the wall at 116.5 N (damage limit 80 N).
        So once the clearance is below body_yield_distance_m the reference stops where the
        arm is (no lead, no pressing on), which leaves the guard the only force on the arm
        until the clearance is back above 1.5 times the distance. In the 186 episodes of
        E3 runs 10 and 11 and E4 on 1f62605 the guard's force never reached 8 N (a clearance
        of about 1.2 cm), so the rule acts only where a catastrophe is near.
        """
        nearest = None if repulsion is None else repulsion.nearest
        limit_m = self.config.body_yield_distance_m * (1.5 if self._yielding else 1.0)
        # 0 turns the rule off: a clearance below zero (the body in a wall) must not yield
        self._yielding = (limit_m > 0.0 and nearest is not None and nearest.link >= 0
                          and nearest.distance_m < limit_m)
        return nearest.distance_m if self._yielding else None

    def _planar_force_limit_n(self, repulsion: BodyRepulsion | None) -> float | None:
        """The task's planar force clamp for this cycle: lower as the body nears the cabinet.

        Bags of E3 9 s5 (2026-12-24) held the end effector pressing into the gap between two
        objects by the left wall: the reference ran 6 cm ahead, the push rose to 16 to 18 N
        through the wrist and forearm, and the elbow's clearance to the wall fell with it,
        from 16 to 10 mm in a second, until the yield dropped the push at once; then the
        arm went on and pressed again, five times in one episode, and in two full runs of
        that day the elbow met the wall (373.1 N). The clearance follows the push, so the
        push now follows the clearance: across the guard's band, from its activation
        distance down to body_yield_distance_m, the clamp falls linearly from the gains'
        max_planar_force_n to zero, the way speed and separation monitoring (ISO/TS 15066)
        scales a robot's speed with its distance to a person. Outside the band (everywhere
        but near a wall, in most episodes) nothing changes. None: the gains' clamp (also with
        body_press_scaling false). It was off for a day because test_with_bridge's fixed box
        read 0 N of press with it on; that was the test probe losing the skin's messages
        (b096a51): the arm's body stays over 5 cm from every wall in that test.
        """
        nearest = None if repulsion is None else repulsion.nearest
        if not self.config.body_press_scaling or nearest is None or nearest.link < 0:
            return None
        band_hi = self.guard.config.activation_distance_m
        band_lo = min(self.config.body_yield_distance_m, band_hi)
        if band_hi <= band_lo or nearest.distance_m >= band_hi:
            return None
        share = (nearest.distance_m - band_lo) / (band_hi - band_lo)
        return self.config.gains.max_planar_force_n * float(np.clip(share, 0.0, 1.0))

    def _runaway_check(self, qd: np.ndarray) -> str | None:
        """Why not to command (a joint far faster than any tracking needs), or None.

        Explicit torques go unstable when they reach the arm several steps late (a paced
        bridge that has fallen behind real time); then publishing nothing hands the arm to the
        bridge's own stable hold. Commanding resumes once every joint is slow again, with the
        reference re-anchored where the arm is and the plan rejoined from there.
        """
        speed = float(np.max(np.abs(qd)))
        cfg = self.config
        if speed > cfg.runaway_speed_rad_s or (self._runaway and speed > cfg.resume_speed_rad_s):
            self._runaway = True
            return f'arm running away ({speed:.2f} rad/s): not commanding, the bridge holds'
        if self._runaway:
            self._runaway = False
            plan = self.follower.plan
            self.follower = PathFollower(cfg.speed_m_s, cfg.accel_m_s2)
            self._pending_plan = plan
            self._tilt_rad = None
        return None

    def _jumped(self, q: np.ndarray, dt_s: float) -> bool:
        """Joints moved further than the arm can move in dt (the simulation was reset)."""
        if self._last_q is None:
            return False
        reach = max(JUMP_RAD, MAX_JOINT_SPEED_RAD_S * dt_s)
        return bool(np.max(np.abs(np.asarray(q) - self._last_q)) > reach)

    def _hold_reason(self, now_s: float, at_end: bool) -> str:
        cfg = self.config
        if not self.follower.has_plan:
            return 'no plan' if self._plan_time_s is None else 'empty plan'
        if cfg.plan_timeout_s > 0.0 and now_s - self._plan_time_s > cfg.plan_timeout_s:
            return 'plan stale'
        if cfg.tactile_timeout_s > 0.0 and (
                self._contact_time_s is None
                or now_s - self._contact_time_s > cfg.tactile_timeout_s):
            return 'no tactile data'
        return 'at end of plan' if at_end else ''

    def update(self, q: np.ndarray, qd: np.ndarray, now_s: float) -> CycleResult:
        """Compute this cycle's torque from a validated joint state measured at now_s."""
        if self._last_time_s is not None and (now_s < self._last_time_s
                                              or self._jumped(q, now_s - self._last_time_s)):
            self.reset()   # time went back or the arm was put elsewhere: a new episode
        self._last_q = np.asarray(q, dtype=float).copy()
        dt = 0.0 if self._last_time_s is None else min(now_s - self._last_time_s,
                                                       MAX_CYCLE_DT_S)
        self._last_time_s = now_s
        arm = self.model.state(q, qd, coriolis=self.config.compensate_coriolis)
        stopped = self._runaway_check(qd)
        if stopped is not None:
            return CycleResult(command=None, state=ControlState.STOPPED, reason=stopped,
                               reference=arm.x.copy(), position=arm.x, tracking_error_m=0.0,
                               force_n=self._contact.force_n)
        if self.follower.position is None:
            self.follower.anchor(arm.x[:2])
            if self._pending_plan is not None:
                self.follower.set_plan(self._pending_plan)
                self._pending_plan = None
        contact = self._contact
        if (self.config.tactile_timeout_s > 0.0 and self._contact_time_s is not None
                and now_s - self._contact_time_s > self.config.tactile_timeout_s):
            contact = NO_CONTACT
        action = self.supervisor.step(contact, dt)
        repulsion = self.guard.repulsion(q, qd, arm.mass) if self.guard is not None else None
        yield_clearance_m = self._body_yields(repulsion)
        reason = self._hold_reason(now_s, at_end=False)
        lead_m = float(np.linalg.norm(self.follower.position - arm.x[:2]))
        if reason == '' and lead_m > self.lead_limit_m:
            reason = 'arm held back (reference lead at the force clamp)'
        if action.backing_off:
            if action.retreat_m > 0.0:
                self.follower.retreat(action.retreat_m)
            else:
                self.follower.displace(action.displacement)
            ref = self.follower.step(dt, advance=False, speed_scale=0.0)
            state, reason = ControlState.BACKOFF, 'contact force over the limit'
        elif yield_clearance_m is not None:
            self.follower.displace(arm.x[:2] - self.follower.position)
            ref = self.follower.step(dt, advance=False, speed_scale=0.0)
            self._press_m = 0.0
            state = ControlState.HOLD
            reason = (f'arm body {1e3 * yield_clearance_m:.0f} mm from the cabinet: the task '
                      'yields to the body guard')
        else:
            ref = self.follower.step(dt, advance=reason == '', speed_scale=action.speed_scale)
            if reason == '' and ref.at_end:
                reason = 'at end of plan'
            state = ControlState.TRACK if reason == '' else ControlState.HOLD
        position = ref.position
        if ref.at_end and not action.backing_off and yield_clearance_m is None:
            position = self._press_at_end(ref.position, arm.x[:2], dt, action.speed_scale)
            if self._press_m > 0.0:
                reason = f'at end of plan, pressing on ({1e3 * self._press_m:.0f} mm past it)'
        x_d = np.array([position[0], position[1], self.config.ee_height_m])
        xd_d = np.array([ref.velocity[0], ref.velocity[1], 0.0])
        target = Target(x=x_d, xd=xd_d, yaw_rad=self.yaw_rad, q_home=self.config.q_home,
                        tilt_rad=self._slew_tilt(arm.rot, self._tilt_goal(contact, arm, dt),
                                                 dt),
                        planar_force_limit_n=self._planar_force_limit_n(repulsion))
        command = compute_torque(arm, target, self.config.gains,
                                 None if repulsion is None else repulsion.tau)
        nearest = None if repulsion is None else repulsion.nearest
        return CycleResult(command=command, state=state, reason=reason, reference=x_d,
                           position=arm.x,
                           tracking_error_m=float(np.linalg.norm(x_d[:2] - arm.x[:2])),
                           force_n=contact.force_n,
                           body_clearance_m=(float('inf') if nearest is None
                                             else nearest.distance_m),
                           body_guard_force_n=0.0 if repulsion is None else repulsion.force_n,
                           body_yield=yield_clearance_m is not None)
