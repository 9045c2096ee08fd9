"""The `sim_bridge` node: the PyBullet cabinet and e-skin arm behind the PaiP topics.

A thin ROS layer over ``SimBridge``: parameters, publishers, the effort-command subscription,
the scenario services and the stepping loop (paced at a real-time factor, or lockstep with the
controller). Everything physical lives in the plain modules.
"""
from __future__ import annotations

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from paip_bringup.node_main import run_node
from paip_bringup.params import ParameterError, ParamSpec, declare_parameters
from paip_msgs.msg import EpisodeStatus, ObjectArray, ProximityArray, TactileArray
from paip_msgs.srv import LoadScenario
from rcl_interfaces.msg import SetParametersResult
from paip_bringup.paip_node import PaipNode
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from paip_sim_bridge import messages, scenario
from paip_sim_bridge.arm import HOME_JOINT_POSITIONS, ROBOT_BASE_XYZ, CommandStatus
from paip_sim_bridge.bridge_core import SimBridge
from paip_sim_bridge.bridge_params import (bridge_config_from_params, generator_config,
                                           scenario_from_params)
from paip_sim_bridge.lockstep import LockstepAnswers

WARN_THROTTLE_S = 2.0
# Paced mode polls at 1 kHz to keep its steps on schedule. Lockstep steps from the command
# callback and waits there for a step due within LOCKSTEP_POLL_S, so its timer only needs to
# catch the time-out and the steps due later (a real-time factor below about 0.4): at 1 kHz it
# woke 26 times per step of a loop running at 0.16 of real time, a third of the bridge's CPU
# on the two cores the six nodes share.
TIMER_PERIOD_S = 0.001
LOCKSTEP_POLL_S = 0.01
MAX_BURST_WALL_S = 0.005
MAX_LAG_S = 0.1
MODES = ('paced', 'lockstep')

PARAMS = [
    ParamSpec('gui', False, 'Show the PyBullet GUI (needs a display); false runs DIRECT.',
              read_only=True),
    ParamSpec('mode', 'paced', 'paced: step at real_time_factor; lockstep: after each published '
              'state wait for the effort command that answers it, and (real_time_factor > 0) '
              'never run ahead of real_time_factor.',
              choices=MODES),
    ParamSpec('real_time_factor', 1.0, 'Sim seconds per wall second at most; 0 = as fast '
              'as possible.', min=0.0, max=100.0),
    ParamSpec('lockstep_timeout_s', 0.5, 'Lockstep: wall time to wait for a command before '
              'stepping once with the safe hold.', min=0.001, max=60.0),
    ParamSpec('command_timeout_s', 0.05, 'Sim time without a valid effort command after which '
              'the bridge holds the arm (joint PD + gravity to where it is).', min=0.0, max=10.0,
              read_only=True),
    ParamSpec('physics_hz', 240.0, 'Physics rate.', min=60.0, max=2000.0, read_only=True),
    ParamSpec('solver_iterations', 50, 'PyBullet constraint-solver iterations per step.',
              min=1, max=500, read_only=True),
    ParamSpec('robot_base_xyz', list(ROBOT_BASE_XYZ), 'KUKA iiwa base position in world, m.',
              read_only=True),
    ParamSpec('home_joint_positions', list(HOME_JOINT_POSITIONS), 'Joint positions at start '
              'and after reset, rad (control point at (0.575, 0.08, 0.10), tool down).',
              read_only=True),
    ParamSpec('joint_damping', 0.05, 'Joint damping of the simulated arm, N m s/rad.',
              min=0.0, max=0.25, read_only=True),
    ParamSpec('ee_height_m', 0.10, 'Control-point height above the shelf while working; '
              'generated targets lie at this height.', min=0.02, max=0.4,
              read_only=True),
    ParamSpec('workspace_min_xy', [0.30, 0.05], 'Workspace (map) corner, world, m.',
              read_only=True),
    ParamSpec('workspace_max_xy', [0.85, 0.60], 'Workspace (map) far corner, world, m.',
              read_only=True),
    ParamSpec('cabinet_height_m', 0.75, 'Interior height of the cabinet (top panel), m.',
              min=0.3, max=2.0, read_only=True),
    ParamSpec('scenario_file', '', 'YAML or JSON scenario to load at start; empty: generate '
              'one from the parameters below.',
              read_only=True),
    ParamSpec('seed', 0, 'Scenario generator seed.', min=0, max=2**32 - 1,
              read_only=True),
    ParamSpec('object_count', 6, 'Objects in a generated scenario.', min=1, max=15,
              read_only=True),
    ParamSpec('fixed_probability', 0.1, 'Probability that a generated object is fixed.',
              min=0.0, max=1.0,
              read_only=True),
    ParamSpec('inoperable_probability', scenario.INOPERABLE_PROBABILITY,
              'Probability that a generated movable object is inoperable in one theta '
              'component (too stiff, too damped or too heavy for the arm to push).',
              min=0.0, max=1.0,
              read_only=True),
    ParamSpec('target_count', 1, 'Targets in a generated scenario.', min=1, max=3,
              read_only=True),
    ParamSpec('target_placement', scenario.DEFAULT_TARGET_PLACEMENT,
              "How generated targets are drawn: 'mixed' (half the time at an operable object's "
              "centre, else anywhere) or 'occupied' (always "
              'inside an operable object where one reaches the target window, the case of '
              'Fig. 6); also used by /paip/sim/load_scenario.',
              choices=scenario.TARGET_PLACEMENTS, read_only=True),
    ParamSpec('fill_ratio', 0.0, 'Fraction of the workspace the objects should cover; 0: the '
              "generator's default sizes.", min=0.0, max=1.0,
              read_only=True),
    ParamSpec('shapes', list(scenario.SHAPES), 'Allowed object contours.',
              read_only=True),
    ParamSpec('clock_rate_hz', 240.0, 'Rate of /clock, Hz of sim time (at most physics_hz). '
              'Every node on sim time wakes for each /clock message; a lower rate costs timer '
              'resolution (a timer fires on the first /clock at or after it is due).',
              min=1.0, max=2000.0, read_only=True),
    ParamSpec('ee_odom_rate_hz', 240.0, 'Rate of /paip/ee_odom, Hz of sim time (at most '
              'physics_hz; /joint_states is published every step, the controller answers '
              'each). Keep it a multiple of tactile_rate_hz so every skin frame has the arm '
              'state of its own step.', min=1.0, max=2000.0, read_only=True),
    ParamSpec('proximity_rays', 128, 'Proximity rays of the whole skin.', min=8, max=1024,
              read_only=True),
    ParamSpec('proximity_range_m', 0.05, 'Proximity sensing range, m.', min=0.005, max=0.5,
              read_only=True),
    ParamSpec('proximity_min_range_m', 0.002, 'Readings below this are not trusted, m.',
              min=0.0, max=0.05, read_only=True),
    ParamSpec('proximity_rate_hz', 60.0, 'Proximity cast rate (sim time).', min=1.0,
              max=240.0,
              read_only=True),
    ParamSpec('tactile_rate_hz', 120.0, 'Contact reading rate (sim time).', min=1.0, max=240.0,
              read_only=True),
    ParamSpec('tactile_noise_n', 0.0, 'Standard deviation of the contact-force noise, N.',
              min=0.0, max=10.0, read_only=True),
    ParamSpec('diagnostics_rate_hz', 1.0, 'Rate of the bridge\'s /diagnostics (status '
              "'sim_bridge': steps, lockstep time-outs and expired waits), Hz of sim time; "
              'also published at once when a count changes.', min=0.01, max=240.0,
              read_only=True),
    ParamSpec('ground_truth_rate_hz', 10.0, 'Ground-truth and episode publication rate.',
              min=0.1, max=240.0,
              read_only=True),
    ParamSpec('damage_force_limit_n', 80.0, 'Contact force on the arm counted as damage, N.',
              min=1.0, max=10000.0, read_only=True),
    ParamSpec('success_tolerance_m', 0.005, 'Target reached within this planar distance, m.',
              min=0.0001, max=0.1, read_only=True),
    ParamSpec('inoperable_displacement_m', 0.01, 'An inoperable object displaced more than '
              'this is a catastrophic event, m.', min=0.001, max=0.5, read_only=True),
    ParamSpec('workspace_margin_m', 0.03, 'The control point leaving the workspace by more '
              'than this is a catastrophic event, m.', min=0.0, max=0.5, read_only=True),
]


def _every(rate_hz: float, physics_hz: float) -> int:
    """Steps between two publications at a rate."""
    return max(1, int(round(physics_hz / rate_hz)))


class SimBridgeNode(PaipNode):
    """Publishes the arm, the skin and the ground truth; applies checked effort commands."""

    def __init__(self, **node_kwargs) -> None:
        super().__init__('sim_bridge', **node_kwargs)
        self.p = declare_parameters(self, PARAMS)
        self.bridge = SimBridge(bridge_config_from_params(self.p), self._initial_scenario())
        if self.bridge.gui_unavailable:
            self.get_logger().warn('gui requested but no DISPLAY is set: running DIRECT')
        self._qos()
        self.create_subscription(Float64MultiArray, '/paip/effort_command', self._on_command,
                                 QoSProfile(depth=10))
        self.create_service(LoadScenario, '/paip/sim/load_scenario', self._on_load)
        self.create_service(Trigger, '/paip/sim/reset', self._on_reset)
        hz = self.p.physics_hz
        self._clock_every = _every(self.p.clock_rate_hz, hz)
        self._odom_every = _every(self.p.ee_odom_rate_hz, hz)
        self._prox_every = _every(self.p.proximity_rate_hz, hz)
        self._tact_every = _every(self.p.tactile_rate_hz, hz)
        self._gt_every = _every(self.p.ground_truth_rate_hz, hz)
        self._diagnostics_every = _every(self.p.diagnostics_rate_hz, hz)
        self._was_holding = True
        self._answered = False
        self._commanded = False   # any effort command accepted yet (a controller is up)
        self._step_pending = False
        self._answers = LockstepAnswers(self.p.lockstep_timeout_s)
        self._published_wall = time.monotonic()
        self._pace_origin()
        self.publish_state(full=True)
        self.timer = self.create_timer(self._timer_period_s(), self._on_timer)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._on_parameters)
        self.get_logger().info(
            f'sim_bridge up: {len(self.bridge.scenario.objects)} objects, '
            f'{self.bridge.skin.layout.unit_count} skin units, '
            f'{self.bridge.skin.layout.ray_count} rays, mode {self.p.mode}, '
            f'real_time_factor {self.p.real_time_factor}; holding the arm at home until '
            'effort commands arrive on /paip/effort_command')

    # ------------------------------------------------------------------ set-up

    def _initial_scenario(self) -> scenario.Scenario:
        """The scenario named by the parameters (a refused one ends the node with status 2)."""
        p = self.p
        try:
            named = scenario_from_params(p)
            return self._check_workspace(named) if p.scenario_file else named
        except scenario.ScenarioError as error:
            raise ParameterError(f'scenario refused: {error}') from None

    def _check_workspace(self, loaded: scenario.Scenario) -> scenario.Scenario:
        """Refuse a scenario made for another workspace than this cabinet's."""
        mine = (list(self.p.workspace_min_xy), list(self.p.workspace_max_xy))
        theirs = (list(loaded.workspace_min_xy), list(loaded.workspace_max_xy))
        if not np.allclose(np.array(mine, dtype=float), np.array(theirs, dtype=float)):
            raise scenario.ScenarioError(
                f'scenario workspace {theirs} differs from the bridge workspace {mine}')
        return loaded

    def _qos(self) -> None:
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pub_clock = self.create_publisher(
            Clock, '/clock', QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.pub_joints = self.create_publisher(JointState, '/joint_states', 10)
        self.pub_odom = self.create_publisher(Odometry, '/paip/ee_odom', 10)
        self.pub_tactile = self.create_publisher(TactileArray, '/paip/tactile', 10)
        self.pub_prox = self.create_publisher(ProximityArray, '/paip/proximity', 10)
        self.pub_truth = self.create_publisher(ObjectArray, '/paip/sim/ground_truth', latched)
        self.pub_episode = self.create_publisher(EpisodeStatus, '/paip/sim/episode', latched)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)

    # ------------------------------------------------------------------ stepping

    def _pace_origin(self) -> None:
        self._wall0 = time.monotonic()
        self._step0 = self.bridge.steps

    def publish_state(self, full: bool = False) -> None:
        """Publish what is due at the current step (everything when ``full``)."""
        b = self.bridge
        t = messages.stamp(b.sim_time_s)
        if full or b.steps % self._clock_every == 0:
            self.pub_clock.publish(messages.clock(t))
        if full or b.steps % self._odom_every == 0:
            self.pub_odom.publish(messages.ee_odometry(t, b.ee_state()))
        if full or b.steps % self._prox_every == 0:
            self.pub_prox.publish(messages.proximity(t, b.proximity()))
        if full or b.steps % self._tact_every == 0:
            self.pub_tactile.publish(messages.tactile(t, b.tactile()))
        events = b.episode_tracker.events
        if full or b.steps % self._gt_every == 0 or len(events) != self._event_count:
            self.pub_truth.publish(messages.ground_truth(t, b.ground_truth()))
            self.pub_episode.publish(messages.episode(t, b.episode()))
        self._event_count = len(events)
        if full or b.steps % self._diagnostics_every == 0:
            self.publish_diagnostics()
        # Joint states last: they are what a lockstep controller answers, and the skin of the
        # same step should be on the wire before the state that triggers the answer (published
        # first, a controller answered from the skin of the step before).
        self.pub_joints.publish(messages.joint_state(t, b.joint_state()))
        self._answered = False
        self._step_pending = False
        self._published_wall = time.monotonic()

    _event_count = 0
    _step_pending = False

    def _step_and_publish(self) -> None:
        before = len(self.bridge.episode_tracker.events)
        self.bridge.step()
        if self.bridge.holding and not self._was_holding:
            self.get_logger().warn('no fresh effort command: holding the arm where it is',
                                   throttle_duration_sec=WARN_THROTTLE_S)
        self._was_holding = self.bridge.holding
        for event in self.bridge.episode_tracker.events[before:]:
            self.get_logger().warn(f'catastrophic event: {event} (t = '
                                   f'{self.bridge.sim_time_s:.2f} s; strongest contact: '
                                   f'{self.bridge.strongest_contact()})')
        self.publish_state()

    def _behind_schedule(self) -> float:
        """Steps the simulation is behind real_time_factor (inf when unpaced)."""
        rtf = self.p.real_time_factor
        if rtf <= 0.0:
            return float('inf')
        due = (time.monotonic() - self._wall0) * rtf * self.p.physics_hz
        behind = due - (self.bridge.steps - self._step0)
        if behind > MAX_LAG_S * self.p.physics_hz:  # a slow spell is not made up in a burst
            self._pace_origin()
            return 1.0
        return behind

    def _timer_period_s(self) -> float:
        return LOCKSTEP_POLL_S if self.p.mode == 'lockstep' else TIMER_PERIOD_S

    def _wait_s(self) -> float:
        """Wall time until the next step is due at real_time_factor (0 when it is due)."""
        behind = self._behind_schedule()
        if behind >= 1.0:
            return 0.0
        return (1.0 - behind) / (self.p.real_time_factor * self.p.physics_hz)

    def _on_timer(self) -> None:
        if self.p.mode == 'lockstep':
            # Paced lockstep: an answered step waits here while the sim is ahead of real time,
            # so the loop runs at real_time_factor when the machine keeps up, and slower (never
            # with stale torques) when it does not.
            if self._answered and self._step_pending and self._behind_schedule() >= 1.0:
                self._step_pending = False
                self._step_and_publish()
            elif not self._answered and self._answers.resync_due(time.monotonic()):
                self.get_logger().warn(
                    'lockstep: no answer followed a late one within '
                    f'{self.p.lockstep_timeout_s} s (the controller missed a state); stepping '
                    'with the late one', throttle_duration_sec=WARN_THROTTLE_S)
                self.publish_diagnostics()
                self._answer_received()   # the late answer was the last: step with it
            elif (not self._answered and not self._answers.resync_pending()
                  and time.monotonic() - self._published_wall > self.p.lockstep_timeout_s):
                self._report_unanswered()
                if self._commanded:
                    self._answers.timed_out()
                    self.publish_diagnostics()
                self.bridge.hold()
                self._step_and_publish()
            return
        start = time.monotonic()
        while time.monotonic() - start < MAX_BURST_WALL_S:
            if self._behind_schedule() < 1.0:
                return
            self._step_and_publish()

    def _report_unanswered(self) -> None:
        """A step without an answer: expected until a controller is up, a fault after.

        Every episode starts the bridge before the controller, so the hold before the first
        command is the designed start (INFO, once); a controller that stops answering is not.
        """
        if not self._commanded:
            self.get_logger().info('lockstep: no effort command yet; stepping with the hold '
                                   f'every {self.p.lockstep_timeout_s} s until one answers',
                                   once=True)
            return
        self.get_logger().warn('lockstep: no command answered the last state within '
                               f'{self.p.lockstep_timeout_s} s, stepping with the hold (its '
                               'late answer will not step the bridge again)',
                               throttle_duration_sec=WARN_THROTTLE_S)

    def publish_diagnostics(self) -> None:
        """The `sim_bridge` status: WARN once the episode has a lockstep time-out."""
        b = self.bridge
        array = DiagnosticArray(status=[messages.bridge_status(
            self.p.mode, b.episode().episode, b.steps, b.sim_time_s,
            self._answers.timeouts, self._answers.resyncs)])
        array.header.stamp = messages.stamp(b.sim_time_s)
        self.pub_diagnostics.publish(array)

    # ------------------------------------------------------------------ callbacks

    def _check_parameters(self, parameters: list) -> SetParametersResult:
        """Refuse a run-time `mode` that is not one of the choices."""
        for parameter in parameters:
            if parameter.name == 'mode' and parameter.value not in MODES:
                return SetParametersResult(successful=False,
                                           reason=f'mode must be one of {MODES}')
        return SetParametersResult(successful=True)

    def _on_parameters(self, parameters: list) -> None:
        """Apply the run-time tunable parameters (mode and pacing); the rest are read-only."""
        for parameter in parameters:
            setattr(self.p, parameter.name, parameter.value)
        self._answers.resync_s = self.p.lockstep_timeout_s
        self.timer.timer_period_ns = int(self._timer_period_s() * 1e9)
        self._pace_origin()
        self._published_wall = time.monotonic()

    def _on_command(self, msg: Float64MultiArray) -> None:
        checked = self.bridge.set_command(np.asarray(msg.data, dtype=float))
        if checked.status in (CommandStatus.BAD_LENGTH, CommandStatus.NOT_FINITE):
            self.get_logger().warn(f'effort command rejected: {checked.detail}',
                                   throttle_duration_sec=WARN_THROTTLE_S)
            return
        if checked.status is CommandStatus.CLAMPED:
            self.get_logger().warn(f'effort command: {checked.detail}',
                                   throttle_duration_sec=WARN_THROTTLE_S)
        self._commanded = True
        if (self.p.mode == 'lockstep' and not self._answered
                and self._answers.command(time.monotonic())):
            self._answer_received()

    def _answer_received(self) -> None:
        """Lockstep: the newest state is answered; step now or once real time catches up."""
        self._answered = True
        wait_s = self._wait_s()
        if wait_s <= LOCKSTEP_POLL_S:
            time.sleep(wait_s)  # ahead of real time: the loop keeps up, nothing waits on us
            self._step_and_publish()
        else:
            self._step_pending = True  # the timer steps once real time catches up

    def _on_load(self, request: LoadScenario.Request, response: LoadScenario.Response
                 ) -> LoadScenario.Response:
        p = self.p
        try:
            if request.scenario_file:
                new = self._check_workspace(scenario.load(request.scenario_file))
            else:
                new = scenario.generate(generator_config(self.p,
                    int(request.seed), int(request.object_count or p.object_count),
                    float(request.fixed_probability), float(request.inoperable_probability),
                    int(request.target_count or p.target_count),
                    list(request.shapes) or list(scenario.SHAPES), float(request.fill_ratio)))
        except scenario.ScenarioError as error:
            response.success = False
            response.message = str(error)
            self.get_logger().warn(f'load_scenario refused: {error}')
            return response
        self.bridge.load_scenario(new)
        self._after_restart()
        response.success = True
        response.object_count = len(new.objects)
        response.targets = messages.episode(messages.stamp(0.0), self.bridge.episode()).targets
        response.message = (f'loaded {new.name or "scenario"}: {len(new.objects)} objects, '
                            f'{len(new.targets)} targets, fill {new.achieved_fill_ratio():.2f}')
        self.get_logger().info(response.message)
        return response

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response
                  ) -> Trigger.Response:
        self.bridge.reset()
        self._after_restart()
        response.success = True
        response.message = f'episode {self.bridge.episode().episode} started'
        return response

    def _after_restart(self) -> None:
        self._was_holding = True
        self._answers.reset()
        self._pace_origin()
        self.publish_state(full=True)

    def close(self) -> None:
        """Release PyBullet (called by run_node at shutdown)."""
        self.bridge.close()


def main(args: list[str] | None = None) -> int:
    """Entry point of the `sim_bridge` executable."""
    return run_node(SimBridgeNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
