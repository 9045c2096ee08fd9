"""ROS 2 node ``impedance_controller``: the thin layer over paip_control.controller.

Control cycle: by default one command answers each /joint_states message, computed and
published inside its callback (``trigger: joint_state``). The bridge publishes a state every
physics step and, in lockstep, waits for the answer, so the loop runs at exactly 240 Hz sim time
with no missed cycle and the lowest latency; with ``trigger: timer`` a sim-time timer at
``control_rate_hz`` computes from the latest state instead (for a bridge that is not lockstep).
Times come from the bridge's header stamps (joint state, tactile), so the reference advances in
sim time exactly as the physics does. No valid joint state means no command: the bridge holds
the arm by itself when commands stop, while a command computed from a stale or garbled state
would push the arm somewhere wrong.
"""
from __future__ import annotations

import time
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Path
from paip_msgs.msg import TactileArray
from paip_bringup.paip_node import PaipNode
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from paip_bringup.node_main import run_node
from paip_bringup.ros_messages import stamp_seconds
from paip_bringup.params import ParamSpec, declare_parameters
from paip_control.controller import TILT_TRIGGERS, CycleResult, order_joint_state
from paip_control.arm_params import (ARM_MODEL_PARAMS, CABINET_HEIGHT, WORKSPACE_MAX,
                                     WORKSPACE_MIN)
from paip_control.controller_params import controller_from_params
from paip_control.safety import ControlState, strongest_contact

WARN_PERIOD_S = 2.0

PARAMS = [
    *ARM_MODEL_PARAMS,
    ParamSpec('ee_height_m', 0.10, 'Height of the control point above the shelf, m.', 0.0, 1.0),
    ParamSpec('tool_tilt_rate_rad_s', 0.2,
              'The commanded tool tilt moves from the arm\'s own to its goal this fast '
              '(a step turns the wrist past runaway_speed_rad_s), rad/s.', min=0.01, max=10.0),
    ParamSpec('tool_tilt_trigger', 'always',
              'always: hold tool_tilt_rad throughout; contact_ahead: tool down until the skin '
              'meets an object ahead of the wrist (+y), tilted from then on until it meets '
              'one behind it; held_ahead: tool down until the arm has been held '
              'tool_tilt_held_s pressing on past its plan\'s end against an object ahead, '
              'tilted from then on until it meets one behind.', choices=TILT_TRIGGERS),
    ParamSpec('tool_tilt_contact_n', 2.0,
              'Skin force that counts as a contact for tool_tilt_trigger contact_ahead or '
              'held_ahead, N.', min=0.0, max=100.0),
    ParamSpec('tool_tilt_held_s', 1.0,
              'tool_tilt_trigger held_ahead: sim seconds held (control point closing on its '
              'plan\'s end slower than 5 mm/s) pressing on against an object ahead before the '
              'tool tilts.',
              min=0.0, max=60.0),
    ParamSpec('stiffness_n_m', [300.0, 300.0, 600.0], 'Cartesian stiffness K (x, y, z), N/m.'),
    ParamSpec('damping_ns_m', [40.0, 40.0, 60.0], 'Cartesian damping D (x, y, z), N s/m.'),
    ParamSpec('rot_stiffness_nm_rad', [15.0, 15.0, 3.0],
              'Orientation stiffness about world x, y, z (tool down, yaw held), N m/rad.'),
    ParamSpec('rot_damping_nms_rad', [0.3, 0.3, 0.05],
              'Orientation damping about world x, y, z, N m s/rad.'),
    ParamSpec('nullspace_stiffness_nm_rad', 10.0, 'Posture stiffness in the null space, N m/rad.',
              0.0, 1000.0),
    ParamSpec('nullspace_damping_rate_1_s', 10.0,
              'Null-space damping as a decay rate d_n on M qd, 1/s (every self-motion of the '
              'elbow decays at d_n whatever its inertia).', 0.0, 60.0),
    ParamSpec('max_planar_force_n', 10.0,
              'Clamp of the spring force in the shelf plane, N (bounds any push).', 0.0, 200.0),
    ParamSpec('max_vertical_force_n', 30.0, 'Clamp of the vertical spring force, N.',
              0.0, 500.0),
    ParamSpec('torque_limits_nm', [176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0],
              'Per-joint torque saturation, N m.'),
    ParamSpec('damping_dt_limit', 0.3,
              'Largest allowed dt * eig(M^-1 B) of the velocity feedback (stable below 2).',
              0.05, 1.9),
    ParamSpec('physics_dt_s', 1.0 / 240.0, 'Physics step the torques are applied over, s.',
              1e-4, 0.1),
    ParamSpec('compensate_coriolis', True, 'Add C(q, qd) qd to g(q) (inverse dynamics).'),
    ParamSpec('runaway_speed_rad_s', 2.0,
              'A joint faster than this: stop commanding (the bridge holds), rad/s.', 0.1, 100.0),
    ParamSpec('resume_speed_rad_s', 0.2,
              'Commanding resumes once every joint is slower than this, rad/s.', 0.01, 100.0),
    ParamSpec('speed_m_s', 0.05, 'Cruise speed of the reference along the plan, m/s.',
              0.0, 0.5),
    ParamSpec('accel_m_s2', 0.25, 'Acceleration of the reference, m/s^2.', 0.001, 5.0),
    ParamSpec('end_tolerance_m', 0.002,
              'At the end of the plan, an arm further than this from the goal is pressed on, m.',
              0.0, 0.1),
    ParamSpec('end_press_rate_m_s', 0.01,
              'How fast the reference moves past the goal while the arm is held short of it '
              '(0: never), m/s.', 0.0, 0.5),
    ParamSpec('end_press_limit_m', 0.05,
              'The farthest the reference is pressed past the goal, m (off the plan, the '
              'planner has not checked the arm\'s reach).', 0.0, 0.2),
    ParamSpec('plan_timeout_s', 1.0, 'A plan older than this (sim time) is stale: hold. 0: never.',
              0.0, 3600.0),
    ParamSpec('force_limit_n', 15.0, 'Contact-force limit on the skin, N.', 0.1, 500.0),
    ParamSpec('slowdown_fraction', 0.4, 'Force fraction where the reference starts to slow.',
              0.0, 1.0),
    ParamSpec('backoff_fraction', 0.8, 'Force fraction where the reference stops and backs off.',
              0.0, 1.0),
    ParamSpec('resume_fraction', 0.4, 'Force fraction below which tracking resumes.', 0.0, 1.0),
    ParamSpec('backoff_speed_m_s', 0.05, 'Speed of the reference while backing off, m/s.',
              0.0, 0.5),
    ParamSpec('backoff_distance_m', 0.01, 'Least distance backed off before resuming, m.',
              0.0, 0.5),
    WORKSPACE_MIN,
    WORKSPACE_MAX,
    CABINET_HEIGHT,
    ParamSpec('body_guard_distance_m', 0.02,
              'The arm\'s body closer than this to the cabinet is pushed away (0: off), m.',
              0.0, 0.2),
    ParamSpec('body_guard_stiffness_n_m', 1000.0,
              'Repulsion per metre inside body_guard_distance_m, N/m.', 0.0, 1e5),
    ParamSpec('body_guard_damping_ns_m', 400.0,
              'Repulsion per m/s of the point closing on the cabinet, N s/m.', 0.0, 1e4),
    ParamSpec('body_guard_max_force_n', 30.0, 'Clamp of the body guard\'s repulsion, N.',
              0.0, 200.0),
    ParamSpec('body_guard_damping_rate_limit_1_s', 72.0,
              'The guard\'s damper is at most this times the effective mass of the arm\'s '
              'point along the wall\'s normal, so that, applied a control step late, it does '
              'not ring (0: no cap), 1/s.', 0.0, 1000.0),
    ParamSpec('body_guard_braking_distance_m', 0.05,
              'From this clearance in (when larger than body_guard_distance_m) the guard\'s '
              'damper alone brakes the body\'s approach to the cabinet, before its spring '
              'acts, m (0 or up to body_guard_distance_m: with the spring only).', 0.0, 0.2),
    ParamSpec('body_yield_distance_m', 0.01,
              'The arm\'s body closer than this to the cabinet: the reference stops where the '
              'arm is (no lead, no pressing on) until the clearance is 1.5 times this, so the '
              'task cannot push the body through the guard (0: never), m.', 0.0, 0.2),
    ParamSpec('body_press_scaling', True,
              'Within the body guard\'s band (body_guard_distance_m down to '
              'body_yield_distance_m) the task\'s planar force clamp falls linearly to zero '
              'with the body\'s clearance to the cabinet, so a held push cannot bend the elbow '
              'into a wall (false: the full clamp up to the yield).'),
    ParamSpec('tactile_timeout_s', 0.5,
              'Tactile data older than this (sim time): hold, force unknown. 0: not required.',
              0.0, 3600.0),
    ParamSpec('trigger', 'joint_state', 'When a command is computed.',
              choices=('joint_state', 'timer')),
    ParamSpec('control_rate_hz', 240.0, 'Timer rate (trigger: timer), Hz of sim time.',
              1.0, 2000.0),
    ParamSpec('joint_state_timeout_s', 0.05,
              'Timer mode: no command from a joint state older than this (sim time), s.',
              0.001, 10.0),
    ParamSpec('diagnostics_rate_hz', 10.0, 'Rate of /diagnostics messages (sim time), Hz.',
              0.1, 240.0),
    ParamSpec('latency_window_cycles', 2400,
              'Cycles over which /diagnostics reports the latency median and p99.', 10, 10**7),
    ParamSpec('publish_reference', True,
              'Publish the reference of every cycle on /paip/control/reference.'),
]


class ImpedanceControllerNode(PaipNode):
    """Subscribes joint states, plan and tactile; publishes torques and diagnostics."""

    def __init__(self) -> None:
        super().__init__('impedance_controller')
        self.p = p = declare_parameters(self, PARAMS)
        self.controller = controller_from_params(p)
        self.model = self.controller.model
        self._last_stamp_s: float | None = None
        self._latest: tuple[np.ndarray, np.ndarray, list[int], float] | None = None
        self._order: list[int] | None = None
        self._last_result: CycleResult | None = None
        self._last_diag_s: float | None = None
        self._tool_tilted = self.controller.tool_tilted
        self._body_yield = False
        self._latency_s: deque[float] = deque(maxlen=p.latency_window_cycles)
        self._stamp_gaps = 0
        self._cycles = 0
        self._rejected = 0
        self._warned: dict[str, float] = {}
        self._last_state_wall = time.monotonic()
        self._effort_pub = self.create_publisher(Float64MultiArray, '/paip/effort_command', 10)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._ref_pub = self.create_publisher(PointStamped, '/paip/control/reference', 10)
        # Tactile and plan before joint states: rclpy's executor takes ready subscriptions in
        # the order they were made, so a step's skin frame that is already here is read before
        # the joint state of that step computes the command.
        self.create_subscription(TactileArray, '/paip/tactile', self._on_tactile, 10)
        self.create_subscription(Path, '/paip/plan', self._on_plan, 10)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, 10)
        if p.trigger == 'timer':
            self.create_timer(1.0 / p.control_rate_hz, self._on_timer)
        self.create_timer(1.0, self._watchdog, clock=_steady_clock())
        self.get_logger().info(
            f'impedance_controller up: trigger {p.trigger}, K {p.stiffness_n_m} N/m, '
            f'speed {p.speed_m_s} m/s, force limit {p.force_limit_n} N')

    def close(self) -> None:
        """Release the kinematics client (called by run_node on shutdown)."""
        self.model.close()

    def _warn(self, kind: str, text: str) -> None:
        """Count a refused input and warn, at most once per WARN_PERIOD_S for each kind."""
        self._rejected += 1
        now = time.monotonic()
        if now - self._warned.get(kind, -np.inf) >= WARN_PERIOD_S:
            self._warned[kind] = now
            self.get_logger().warning(text)

    def _on_joint_state(self, msg: JointState) -> None:
        t_in = time.perf_counter()
        checked = order_joint_state(list(msg.name), msg.position, msg.velocity,
                                    self.model.joint_names)
        if isinstance(checked, str):
            self._warn(checked, f'joint state refused ({checked}): no command from it')
            return
        stamp = stamp_seconds(msg.header.stamp)
        if self._last_stamp_s is not None and stamp < self._last_stamp_s - 0.5:
            self.get_logger().info('sim time went back: new episode, reference reset')
        elif self._last_stamp_s is not None and stamp <= self._last_stamp_s:
            self._warn('stamp', f'joint state stamp {stamp:.4f} s not after '
                       f'{self._last_stamp_s:.4f} s: ignored')
            return
        if (self._last_stamp_s is not None
                and stamp - self._last_stamp_s > 1.5 * self.p.physics_dt_s):
            self._stamp_gaps += 1   # the bridge stepped without a state reaching us
        self._last_stamp_s = stamp
        self._last_state_wall = time.monotonic()
        q, qd, index = checked
        self._latest = (q, qd, index, stamp)
        if self.p.trigger == 'joint_state':
            self._cycle(q, qd, index, stamp, t_in)

    def _on_timer(self) -> None:
        if self._latest is None:
            return
        q, qd, index, stamp = self._latest
        now = self.get_clock().now().nanoseconds * 1e-9
        if now - stamp > self.p.joint_state_timeout_s:
            return   # stale state: STOPPED (reported by the watchdog), nothing published
        self._cycle(q, qd, index, stamp, time.perf_counter())

    def _cycle(self, q: np.ndarray, qd: np.ndarray, index: list[int], stamp: float,
               t_in: float) -> None:
        result = self.controller.update(q, qd, stamp)
        self._log_tilt_change()
        self._log_body_yield(result)
        if result.command is None:
            self._warn('runaway', f'{result.reason}')
            self._last_result = result
            if self._last_diag_s is None or stamp - self._last_diag_s >= 0.1:
                self._last_diag_s = stamp
                self._publish_diagnostics(result, stamp)
            return
        tau = result.command.tau
        if not np.all(np.isfinite(tau)):
            self._warn('torque', 'computed torque is not finite: no command')
            return
        out = np.zeros(len(index))
        out[index] = tau
        command = Float64MultiArray()
        command.data = out.tolist()
        self._effort_pub.publish(command)
        self._latency_s.append(time.perf_counter() - t_in)
        self._cycles += 1
        self._last_result = result
        if self.p.publish_reference:
            ref = PointStamped()
            ref.header.stamp = Time(seconds=stamp).to_msg()
            ref.header.frame_id = 'world'
            ref.point.x, ref.point.y, ref.point.z = (float(v) for v in result.reference)
            self._ref_pub.publish(ref)
        if (self._last_diag_s is None or stamp < self._last_diag_s
                or stamp - self._last_diag_s >= 1.0 / self.p.diagnostics_rate_hz):
            self._last_diag_s = stamp
            self._publish_diagnostics(result, stamp)

    def _log_tilt_change(self) -> None:
        """One INFO each time the tilt trigger tilts the tool or sets it down again.

        Why: the tilt changes what the wrist's front clears (tool_tilt_trigger), and an
        episode's log should say when it acted; only triggers that change it are logged.
        """
        tilted = self.controller.tool_tilted
        if tilted == self._tool_tilted:
            return
        self._tool_tilted = tilted
        if self.p.tool_tilt_rad == 0.0 or self.p.tool_tilt_trigger == 'always':
            return
        if tilted:
            self.get_logger().info(
                f'tool tilting to {self.p.tool_tilt_rad:.4f} rad ({self.p.tool_tilt_trigger})')
        else:
            self.get_logger().info('tool down again (a contact behind the wrist, or a reset)')

    def _log_body_yield(self, result: CycleResult) -> None:
        """A WARN when the task starts yielding to the body guard, throttled.

        Why: a yield means the arm's body came within body_yield_distance_m of the cabinet,
        one step short of a damaging contact, and the plan is held until it clears; an episode's
        log should say so. Throttled because the clearance can cross the hysteresis band
        several times a second while a push and the guard work against each other.
        """
        if result.body_yield and not self._body_yield:
            self.get_logger().warning(f'{result.reason} (plan held until the clearance is '
                                      f'{1.5e3 * self.p.body_yield_distance_m:.0f} mm)',
                                      throttle_duration_sec=2.0)
        self._body_yield = result.body_yield

    def _on_plan(self, msg: Path) -> None:
        points = [(ps.pose.position.x, ps.pose.position.y) for ps in msg.poses]
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(xy)):
            self._warn('plan', 'plan with non-finite points refused')
            return
        if msg.header.frame_id not in ('', 'world'):
            self._warn('frame',
                       f"plan in frame '{msg.header.frame_id}' refused: expected 'world'")
            return
        now = self._last_stamp_s if self._last_stamp_s is not None else 0.0
        self.controller.set_plan(xy, now)

    def _on_tactile(self, msg: TactileArray) -> None:
        elements = [e for e in msg.elements if e.in_contact]
        contact = strongest_contact(
            [e.normal_force_n for e in elements],
            [(e.normal.x, e.normal.y, e.normal.z) for e in elements])
        stamp = stamp_seconds(msg.header.stamp)
        now = stamp if stamp > 0.0 else (self._last_stamp_s or 0.0)
        self.controller.set_contact(contact, now)

    def _watchdog(self) -> None:
        """Wall-clock check: report STOPPED when joint states have stopped arriving.

        Before the first joint state this is the designed start (a graph may bring the
        controller up before the bridge, which takes seconds to load a full cabinet): one
        INFO. Joint states that stop after they have flowed are a fault: a throttled WARN.
        """
        if time.monotonic() - self._last_state_wall <= 1.0:
            return
        if self._last_stamp_s is None:
            self.get_logger().info('waiting for the first joint state on /joint_states: '
                                   'not commanding', once=True)
        else:
            self.get_logger().warning('no joint states for over 1 s: not commanding',
                                      throttle_duration_sec=10.0)
        self._publish_diagnostics(None, self._last_stamp_s or 0.0)

    def _publish_diagnostics(self, result: CycleResult | None, stamp: float) -> None:
        status = DiagnosticStatus(name='impedance_controller', hardware_id='paip_arm')
        lat = np.asarray(self._latency_s) * 1e3 if self._latency_s else np.zeros(1)
        values = {'cycles': str(self._cycles), 'rejected_inputs': str(self._rejected),
                  'stamp_gaps': str(self._stamp_gaps), 'stamp_s': f'{stamp:.6f}',
                  'latency_ms_p50': f'{np.median(lat):.4f}',
                  'latency_ms_p99': f'{np.percentile(lat, 99):.4f}',
                  'tool_tilt_rad': f'{self.controller.commanded_tilt_rad:.4f}'}
        if result is None or result.command is None:
            status.level = DiagnosticStatus.ERROR
            status.message = ControlState.STOPPED.value
            values['reason'] = 'no joint states' if result is None else result.reason
        else:
            status.level = (DiagnosticStatus.WARN if result.state == ControlState.BACKOFF
                            or result.body_guard_force_n > 0.0 else DiagnosticStatus.OK)
            status.message = result.state.value
            values.update({
                'reason': result.reason,
                'tracking_error_m': f'{result.tracking_error_m:.6f}',
                'force_n': f'{result.force_n:.4f}',
                'reference_x': f'{result.reference[0]:.6f}',
                'reference_y': f'{result.reference[1]:.6f}',
                'ee_x': f'{result.position[0]:.6f}', 'ee_y': f'{result.position[1]:.6f}',
                'ee_z': f'{result.position[2]:.6f}',
                'torque_saturated': str(result.command.saturated),
                'damping_scale': f'{result.command.damping_scale:.4f}',
                'peak_force_n': f'{self.controller.supervisor.peak_force_n:.4f}',
                'body_clearance_m': f'{result.body_clearance_m:.4f}',
                'body_guard_force_n': f'{result.body_guard_force_n:.4f}',
                'body_yield': str(result.body_yield),
            })
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = Time(seconds=stamp).to_msg()
        self._diag_pub.publish(array)


def _steady_clock():
    from rclpy.clock import Clock, ClockType
    return Clock(clock_type=ClockType.STEADY_TIME)


def main(args: list[str] | None = None) -> int:
    """Entry point of the impedance_controller executable."""
    return run_node(ImpedanceControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
