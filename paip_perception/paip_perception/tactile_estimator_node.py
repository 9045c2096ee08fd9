"""ROS 2 node `tactile_estimator`: the thin layer over PerceptionCore.

Subscribes the bridge's /paip/tactile, /paip/proximity and /paip/ee_odom, checks every frame
(input_checks), feeds the core and publishes the memory pool (/paip/objects) and the observed
grid (/paip/observed_grid), both reliable + transient local depth 1 so late joiners get the
latest state, at publish_rate_hz. /joint_states is not needed: the EE twist the bridge
publishes is J(q) q_dot already (see interaction.py). Service /paip/memory_pool/reset empties
the pool and the grid. /diagnostics (status `tactile_estimator`, diagnostics_rate_hz on the
node's clock) counts each input stream's frames, the frames its stamps show missing (a node
that falls behind loses the oldest frames of its queues silently), the frames dropped by the
checks, and the pool's objects by state.
"""
from __future__ import annotations

from collections import Counter

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Point32, Polygon, Pose, Vector3
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import JointState
from paip_bringup.paip_node import PaipNode
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from paip_bringup.episode import STATE_NAMES
from paip_bringup.node_main import run_node
from paip_bringup.params import ParameterError, ParamSpec, declare_parameters
from paip_bringup.ros_messages import occupancy_grid_msg, stamp_seconds
from paip_msgs.msg import InteractionObject, ObjectArray, ProximityArray, TactileArray
from paip_perception.contact_kinematics import ArmKinematics
from paip_perception.estimator import EstimatorConfig
from paip_perception.input_checks import (EXPECTED_DROPS, StampGuard, check_ee, check_proximity,
                                          check_tactile)
from paip_perception.interaction import InteractionConfig
from paip_perception.memory_pool import PoolConfig
from paip_perception.perception_core import ObjectView, PerceptionCore
from paip_perception.workspace import Workspace

PARAMS = [
    ParamSpec('workspace_min_xy', [0.30, 0.05], 'Workspace corner (x, y), m; shared by all.'),
    ParamSpec('workspace_max_xy', [0.85, 0.60], 'Opposite workspace corner (x, y), m.'),
    ParamSpec('grid_size', 100, 'Cells along x of the workspace grid.', 8, 1000),
    ParamSpec('frame_id', 'world', 'Fixed frame of every input and output.'),
    ParamSpec('publish_rate_hz', 20.0, 'Rate of /paip/objects and /paip/observed_grid, Hz.',
              0.5, 200.0),
    ParamSpec('theta_max', [400.0, 400.0, 20.0],
              'Capability limits [k N/m, c N s/m, f N]: reaching any one means inoperable.'),
    ParamSpec('trace_conf', 100.0, 'T_conf: theta is MODELLED once Tr(P) <= this.', 1e-6, 1e9),
    ParamSpec('min_samples', 30, 'Interaction pairs needed before convergence counts.', 3, 100000),
    ParamSpec('force_noise_std_n', 0.2, 'Skin force noise std (floor of the residual std), N.',
              1e-4, 100.0),
    ParamSpec('prior_std_scale', 1.0, 'Prior std of theta as a multiple of theta_max.', 1e-3, 1e3),
    ParamSpec('forgetting_factor', 1.0, 'RLS forgetting factor lambda (1: none).', 0.9, 1.0),
    ParamSpec('velocity_deadband_m_s', 0.004,
              'Pairs slower than this are not used (friction undefined at rest), m/s.', 0.0, 1.0),
    ParamSpec('gate_sigma', 4.0, 'Outlier gate on the innovation, standard deviations.',
              1.0, 1e9),
    ParamSpec('gate_warmup_samples', 30, 'Pairs before the gate acts.', 0, 100000),
    ParamSpec('max_consecutive_rejections', 20, 'Rejections in a row before the gate reopens.',
              1, 100000),
    ParamSpec('stall_force_n', 21.0,
              'Constant term of the stall bound k_max dx + c_max dx_dot + this: force above it'
              ' proves the object inoperable. Keep below the controller force limit, N.',
              0.5, 1000.0),
    ParamSpec('stall_samples', 6, 'Consecutive tactile frames above the stall bound.',
              1, 10000),
    ParamSpec('stall_max_displacement_m', 0.01,
              'The stall test runs only while the contact has moved at most this far, m.',
              0.0, 1.0),
    ParamSpec('blocked_force_n', 21.0,
              'Force held with the contact at rest for blocked_samples frames that proves an '
              'object blocked (inoperable for this arm); keep below the push of the arm, N.',
              0.5, 1000.0),
    ParamSpec('blocked_samples', 240,
              'Consecutive tactile frames of the blocked test (240: 2 s of the bridge skin at '
              '120 Hz); 0: off.', 0, 100000),
    ParamSpec('confidence_z', 2.0, 'z of the lower bound that proves a limit before converging.',
              0.0, 10.0),
    ParamSpec('bound_min_samples', 15,
              'Interaction pairs the lower bound needs before it may prove a limit (below: '
              'only min_samples, the stall and the blocked test do).', 1, 100000),
    ParamSpec('reuse_angle_deg', 30.0, 'A re-touch within this angle keeps the dx reference.',
              0.0, 180.0),
    ParamSpec('onset_skip_samples', 2, 'Pairs dropped after each contact onset (impact).',
              0, 1000),
    ParamSpec('velocity_source', 'contact',
              'dx_dot from: the contact track (slope of dx), the arm kinematics J(q_c) q_dot'
              ' (needs /joint_states) or the EE twist.', choices=('contact', 'kinematics',
                                                                  'ee_twist')),
    ParamSpec('direction_mode', 'onset',
              'Push direction n of the pairs: fixed at contact onset, or the current contact'
              ' normal (better on boxes, worse on round objects).', choices=('onset', 'current')),
    ParamSpec('block_samples', 8, 'Frames averaged into one interaction pair (even: cancels'
              ' contact chatter).', 1, 1000),
    ParamSpec('velocity_window_samples', 24, 'Frames of the centred dx_dot line fit.', 2, 10000),
    ParamSpec('robot_base_xyz', [0.575, -0.03, 0.25],
              'Arm base position in world, m (for velocity_source kinematics).'),
    ParamSpec('cluster_radius_m', 0.02, 'A hit this close to an object point joins it, m.',
              0.001, 0.5),
    ParamSpec('contact_association_m', 0.03, 'A contact this close to an object touches it, m.',
              0.001, 0.5),
    ParamSpec('point_resolution_m', 0.003, 'Object points closer than this are merged, m.',
              0.0, 0.1),
    ParamSpec('max_object_extent_m', 0.16, 'No pool object grows or merges wider than this: a'
              ' hit beyond it starts another object, m (0: no cap). Set it just above the'
              ' widest object the cabinet holds (the generated ones: 0.144 m across).',
              0.0, 10.0),
    ParamSpec('max_points_per_object', 400, 'Cap on stored surface points per object.', 3, 100000),
    ParamSpec('wall_margin_m', 0.006, 'Hits this close to the side walls / back are walls, m.',
              0.0, 0.1),
    ParamSpec('shelf_hit_max_z_m', 0.005, 'Hits below this height are the shelf, m.', -1.0, 1.0),
    ParamSpec('carve_radius_m', 0.003, 'A ray this close to an object point can carve it, m.',
              0.0, 0.1),
    ParamSpec('carve_margin_m', 0.01, 'A ray must end this far beyond a point to carve it, m.',
              0.0, 1.0),
    ParamSpec('sweep_max_z_m', 0.14,
              'Only rays starting this low (below the shortest object) sweep free space or'
              ' carve points; higher rays pass over short objects, m.', -1.0, 2.0),
    ParamSpec('unmodelled_prior_cost', 0.5, 'Operational cost published for UNMODELLED objects.',
              0.0, 1.0),
    ParamSpec('restart_jump_s', 1.0,
              'A stamp this far back is a sim restart: the pool is cleared, s.', 0.0, 1e6),
    ParamSpec('warn_throttle_s', 2.0, 'Minimum period of repeated input warnings, s.',
              0.0, 3600.0),
    ParamSpec('input_queue_depth', 100,
              'Subscription queue depth of every sensor input; a full queue loses its oldest'
              ' frame, which /diagnostics counts as missed.', 1, 100000),
    ParamSpec('diagnostics_rate_hz', 1.0, 'Rate of /diagnostics messages (node clock), Hz.',
              0.01, 100.0),
]

STREAMS = ('tactile', 'proximity', 'ee', 'joint_states')

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class TactileEstimatorNode(PaipNode):
    """Memory pool and observed grid from the e-skin."""

    def __init__(self) -> None:
        super().__init__('tactile_estimator')
        p = declare_parameters(self, PARAMS)
        self.p = p
        self.workspace, self.core = perception_core(p)
        self.stamp_guards = {name: StampGuard(p.restart_jump_s) for name in STREAMS}
        self.dropped: Counter = Counter()
        self.objects_pub = self.create_publisher(ObjectArray, '/paip/objects', LATCHED)
        self.grid_pub = self.create_publisher(OccupancyGrid, '/paip/observed_grid', LATCHED)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        depth = p.input_queue_depth
        self.create_subscription(TactileArray, '/paip/tactile', self.on_tactile, depth)
        self.create_subscription(ProximityArray, '/paip/proximity', self.on_proximity, depth)
        self.create_subscription(Odometry, '/paip/ee_odom', self.on_odom, depth)
        if self.core.kinematics is not None:
            self.create_subscription(JointState, '/joint_states', self.on_joint_state, depth)
        self.create_service(Trigger, '/paip/memory_pool/reset', self.on_reset)
        self.create_timer(1.0 / p.publish_rate_hz, self.publish)
        self.create_timer(1.0 / p.diagnostics_rate_hz, self.publish_diagnostics)
        self._missed_reported = 0
        self.get_logger().info(
            f'tactile_estimator: grid {self.workspace.width}x{self.workspace.height} at '
            f'{self.workspace.resolution_m:.4f} m, T_conf {p.trace_conf}, publishing at '
            f'{p.publish_rate_hz} Hz')

    # ------------------------------------------------------------------ input
    def _warn(self, topic: str, reasons: Counter) -> None:
        """One throttled warning per topic naming what was dropped and why.

        Every drop is counted (the diagnostics' ``frames_dropped``); those the message contract
        foresees (EXPECTED_DROPS) are logged at DEBUG only, so a warning always means a fault.
        """
        if not reasons:
            return
        self.dropped.update({f'{topic}:{k}': v for k, v in reasons.items()})
        faults = {k: v for k, v in reasons.items() if k not in EXPECTED_DROPS}
        text = ', '.join(f'{k} x{v}' for k, v in sorted((faults or reasons).items()))
        text = f'{topic}: dropped {text} (totals so far: {sum(self.dropped.values())})'
        # two call sites: rclpy keeps one severity per call site (ValueError on a change)
        if faults:
            self.get_logger().warn(text, throttle_duration_sec=self.p.warn_throttle_s)
        else:
            self.get_logger().debug(text, throttle_duration_sec=self.p.warn_throttle_s)

    def _accept(self, topic: str, header) -> float | None:
        """Stamp and frame checks; a restart clears the pool. None means: drop."""
        if header.frame_id not in ('', self.p.frame_id):
            self._warn(topic, Counter(wrong_frame=1))
            return None
        stamp = stamp_seconds(header.stamp)
        verdict = self.stamp_guards[topic].check(stamp)
        if verdict == 'time_reset':
            self.get_logger().warn(f'{topic}: time jumped back to {stamp:.3f} s: sim restart, '
                                   'clearing the memory pool')
            self.core.reset()
            for name, guard in self.stamp_guards.items():
                if name != topic:
                    guard.last_s = None
            return stamp
        if verdict != 'ok':
            self._warn(topic, Counter({verdict: 1}))
            return None
        return stamp

    def on_odom(self, msg: Odometry) -> None:
        """EE pose and twist."""
        stamp = self._accept('ee', msg.header)
        if stamp is None:
            return
        ee, reasons = ee_state_of(msg)
        self._warn('ee', reasons)
        if ee is not None:
            self.core.on_ee(ee)

    def on_joint_state(self, msg: JointState) -> None:
        """Joint state for the contact velocities (velocity_source kinematics only)."""
        stamp = self._accept('joint_states', msg.header)
        if stamp is None:
            return
        if not self.core.on_joint_state(list(msg.name), list(msg.position), list(msg.velocity),
                                        stamp):
            self._warn('joint_states', Counter(unusable_joint_state=1))

    def on_tactile(self, msg: TactileArray) -> None:
        """Contacts into the pool's estimators."""
        stamp = self._accept('tactile', msg.header)
        if stamp is None:
            return
        frame, reasons = tactile_frame_of(msg, self.workspace)
        self._warn('tactile', reasons)
        results = self.core.on_tactile(frame)
        stalled = [oid for oid, _, outcome in results if outcome == 'stall']
        for oid in stalled:
            self.get_logger().info(self._stall_text(oid))
        if stalled:
            self.publish()

    def _stall_text(self, object_id: int) -> str:
        """Which test proved the object inoperable, and how far it had been pushed before.

        Why say so: a blocked verdict on an object pushed several cm is a jam (a wall or a
        neighbour behind it), a stall bound at the first touch a fixed object; the log is
        where a user reading an UNREACHABLE looks for the difference.
        """
        obj = self.core.pool.objects[object_id]
        est, cfg = obj.estimator, obj.estimator.config
        test = (f'stall bound: over k_max dx + c_max dx_dot + {cfg.stall_force_n:g} N for '
                f'{cfg.stall_samples} frames' if est.stall_test == 'bound' else
                f'blocked: {cfg.blocked_force_n:g} N or more at rest for '
                f'{cfg.blocked_samples} frames')
        return (f'object {object_id} proven inoperable ({test}; {est.stall_force_n:.1f} N, '
                f'pushed {obj.path_m * 100:.1f} cm since first sensed): publishing now')

    def on_proximity(self, msg: ProximityArray) -> None:
        """Rays into the grid and the pool."""
        stamp = self._accept('proximity', msg.header)
        if stamp is None:
            return
        scan, reasons = proximity_scan_of(msg, self.workspace)
        self._warn('proximity', reasons)
        if scan is not None:
            self.core.on_proximity(scan)

    def on_reset(self, _request: Trigger.Request, response: Trigger.Response):
        """Empty the pool and the grid."""
        count = len(self.core.pool.objects)
        self.core.reset()
        for guard in self.stamp_guards.values():
            guard.last_s = None
        response.success = True
        response.message = f'memory pool reset ({count} objects forgotten)'
        self.get_logger().info(response.message)
        return response

    # ------------------------------------------------------------------ output
    def publish(self) -> None:
        """Publish the pool and the grid."""
        stamp = self.get_clock().now().to_msg()
        objects = ObjectArray()
        objects.header.stamp = stamp
        objects.header.frame_id = self.p.frame_id
        objects.objects = [to_msg(view) for view in self.core.views()]
        self.objects_pub.publish(objects)
        self.grid_pub.publish(grid_msg(self.core.grid_data(), self.workspace, stamp,
                                       self.p.frame_id))

    def publish_diagnostics(self) -> None:
        """Input health and pool size; WARN while skin frames go missing."""
        missed = sum(guard.missed for guard in self.stamp_guards.values())
        status = input_status(self.stamp_guards, self.dropped, self.core.views(),
                              missed > self._missed_reported)
        self._missed_reported = missed
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(array)


def perception_core(p) -> tuple[Workspace, PerceptionCore]:
    """The workspace and the core that parameters ``p`` (PARAMS' names) describe.

    A function of its own so that a recorded episode's pool can be rebuilt offline with the
    node's exact configuration (scripts/perception_of_bag.py). Raises ParameterError.
    """
    try:
        workspace = Workspace.from_lists(p.workspace_min_xy, p.workspace_max_xy, p.grid_size)
    except ValueError as error:
        raise ParameterError(f'workspace refused: {error}') from None
    if len(p.theta_max) != 3 or min(p.theta_max) <= 0:
        raise ParameterError('parameter theta_max refused: needs 3 positive values')
    kinematics = None
    if p.velocity_source == 'kinematics':
        if len(p.robot_base_xyz) != 3:
            raise ParameterError('parameter robot_base_xyz refused: needs 3 values')
        kinematics = ArmKinematics(base_xyz=p.robot_base_xyz)
    core = PerceptionCore(
        workspace,
        PoolConfig(p.cluster_radius_m, p.contact_association_m, p.point_resolution_m,
                   p.max_points_per_object, p.wall_margin_m, p.shelf_hit_max_z_m,
                   p.carve_radius_m, p.carve_margin_m, p.sweep_max_z_m,
                   p.max_object_extent_m),
        EstimatorConfig(tuple(p.theta_max), p.force_noise_std_n, p.prior_std_scale,
                        p.forgetting_factor, p.velocity_deadband_m_s, p.gate_sigma,
                        p.gate_warmup_samples, p.max_consecutive_rejections, p.trace_conf,
                        p.min_samples, p.stall_force_n, p.stall_samples,
                        p.stall_max_displacement_m, p.confidence_z, p.blocked_force_n,
                        p.blocked_samples, p.bound_min_samples),
        InteractionConfig(p.reuse_angle_deg, p.onset_skip_samples,
                          velocity_source=p.velocity_source,
                          direction_mode=p.direction_mode, block_samples=p.block_samples,
                          velocity_window_samples=p.velocity_window_samples),
        unmodelled_prior_cost=p.unmodelled_prior_cost, kinematics=kinematics)
    return workspace, core


def ee_state_of(msg: Odometry) -> tuple:
    """(EeState or None, drop reasons) of one /paip/ee_odom message."""
    stamp = stamp_seconds(msg.header.stamp)
    pos, lin, ang = msg.pose.pose.position, msg.twist.twist.linear, msg.twist.twist.angular
    return check_ee(stamp, (pos.x, pos.y, pos.z), (lin.x, lin.y, lin.z),
                    (ang.x, ang.y, ang.z))


def tactile_frame_of(msg: TactileArray, workspace: Workspace) -> tuple:
    """(TactileFrame, drop reasons) of one /paip/tactile message."""
    stamp = stamp_seconds(msg.header.stamp)
    elements = [(e.unit_id, e.in_contact,
                 (e.contact_point.x, e.contact_point.y, e.contact_point.z),
                 (e.normal.x, e.normal.y, e.normal.z), e.normal_force_n, e.link_name)
                for e in msg.elements]
    return check_tactile(stamp, elements, workspace)


def proximity_scan_of(msg: ProximityArray, workspace: Workspace) -> tuple:
    """(ProximityScan or None, drop reasons) of one /paip/proximity message."""
    stamp = stamp_seconds(msg.header.stamp)
    return check_proximity(
        stamp, msg.unit_ids, np.asarray(msg.origins), np.asarray(msg.directions),
        np.asarray(msg.ranges), msg.min_range_m, msg.max_range_m, workspace)


def to_msg(view: ObjectView) -> InteractionObject:
    """One pool object as paip_msgs/InteractionObject."""
    msg = InteractionObject()
    msg.id = int(view.id)
    msg.state = int(view.state)
    cx, cy = (float(v) for v in view.centroid)
    msg.pose = Pose()
    msg.pose.position.x, msg.pose.position.y = cx, cy
    msg.pose.orientation.w = 1.0
    msg.centroid = Point(x=cx, y=cy, z=0.0)
    msg.footprint = Polygon(points=[Point32(x=float(x), y=float(y), z=0.0)
                                    for x, y in view.footprint])
    msg.theta = [float(v) for v in view.theta]
    msg.covariance = [float(v) for v in view.covariance]
    msg.trace = float(view.trace)
    msg.sample_count = int(view.samples)
    msg.operable = bool(view.operable)
    msg.fixed = False
    msg.operational_cost = float(view.operational_cost)
    msg.displacement = Vector3(x=float(view.displacement[0]), y=float(view.displacement[1]))
    return msg


def input_status(guards: dict[str, StampGuard], dropped: Counter, views: list[ObjectView],
                 missing_now: bool) -> DiagnosticStatus:
    """The `tactile_estimator` status: frames per stream, missed, dropped by reason, objects."""
    status = DiagnosticStatus(name='tactile_estimator', hardware_id='paip_eskin')
    status.level = DiagnosticStatus.WARN if missing_now else DiagnosticStatus.OK
    status.message = 'input frames missing' if missing_now else 'ok'
    values = {}
    for name, guard in guards.items():
        values[f'{name}_frames'] = str(guard.accepted)
        values[f'{name}_frames_missed'] = str(guard.missed)
    values['frames_dropped'] = str(sum(dropped.values()))
    for key, count in sorted(dropped.items()):   # '<stream>:<reason>'
        values[f'dropped_{key}'] = str(count)
    values['objects'] = str(len(views))
    for state, name in STATE_NAMES.items():
        values[f'objects_{name}'] = str(sum(view.state == state for view in views))
    values['objects_inoperable'] = str(sum(not view.operable for view in views))
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    return status


def grid_msg(grid: np.ndarray, workspace: Workspace, stamp, frame_id: str) -> OccupancyGrid:
    """The observed grid as OccupancyGrid on the workspace's geometry."""
    return occupancy_grid_msg(np.asarray(grid, dtype=np.int8),
                              (workspace.min_x_m, workspace.min_y_m), workspace.resolution_m,
                              stamp, frame_id)


def main(args: list[str] | None = None) -> int:
    """Entry point of `tactile_estimator`."""
    return run_node(TactileEstimatorNode, args)
