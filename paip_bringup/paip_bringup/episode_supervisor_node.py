"""The episode supervisor: the sixth node of the closed loop, the experimenter's hand.

It reads the task targets from the simulator's episode status, sends them one at a time to the
planner's Reach action, ends the episode on success, a catastrophic event, every target given
up, or the sim-time budget, records the episode as a rosbag2 bag when asked, writes a JSON
summary and (by default) shuts down, so that a runner knows the episode is over.
"""
from __future__ import annotations

import json
import pathlib
import sys
import time

from action_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from rclpy.action import ActionClient
from paip_bringup.paip_node import PaipNode
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from paip_bringup.episode import (STATE_NAMES, ControllerActivity, EpisodeSummary,
                                  ObjectReport, SkinFrameCount, TargetSequencer,
                                  controller_samples, lockstep_counts, perception_counts)
from paip_bringup.node_main import run_node
from paip_bringup.params import ParamSpec, declare_parameters
from paip_bringup.message_text import message_class
from paip_bringup.recording import BagRecorder
from paip_msgs.action import Reach
from paip_msgs.msg import EpisodeStatus, ObjectArray

PARAMETERS = (
    ParamSpec('episode_budget_s', 120.0, 'Sim-time budget of the episode, s.', min=1.0,
              max=3600.0),
    ParamSpec('ready_timeout_s', 120.0, 'Wall time to wait for the graph to come up, s.',
              min=1.0, max=3600.0),
    ParamSpec('result_file', '', 'Where to write the JSON summary; empty: nowhere.'),
    ParamSpec('bag_path', '', 'Record the episode into this new rosbag2 folder; empty: no.'),
    ParamSpec('record_proximity', False,
              'With bag_path: record /paip/proximity too (the e-skin rays, 60 Hz, about 4 kB '
              'each at 128 rays), so that the memory pool can be rebuilt from the bag '
              '(scripts/perception_of_bag.py). Off by default: the bag grows about 5 times.'),
    ParamSpec('bag_storage', 'mcap', 'Bag storage plugin.', choices=('mcap', 'sqlite3')),
    ParamSpec('shutdown_when_done', True, 'Shut this process down when the episode ends.'),
    ParamSpec('tick_rate_hz', 10.0, 'Rate of the supervision loop, Hz (sim time).', min=1.0,
              max=100.0),
)

# Topic, type, transient local?  What the picture-maker and the experiments need.
RECORDED_TOPICS = (
    ('/paip/cost_map', 'nav_msgs/msg/OccupancyGrid', True),
    ('/paip/observed_grid', 'nav_msgs/msg/OccupancyGrid', True),
    ('/paip/objects', 'paip_msgs/msg/ObjectArray', True),
    ('/paip/planner/arm_reach', 'nav_msgs/msg/OccupancyGrid', True),
    ('/paip/sim/ground_truth', 'paip_msgs/msg/ObjectArray', True),
    ('/paip/sim/episode', 'paip_msgs/msg/EpisodeStatus', True),
    ('/paip/ee_odom', 'nav_msgs/msg/Odometry', False),
    ('/paip/plan', 'nav_msgs/msg/Path', False),
    ('/paip/motion_intent', 'paip_msgs/msg/MotionIntent', False),
    ('/paip/planner/stats', 'paip_msgs/msg/PlannerStats', False),
    ('/paip/tactile', 'paip_msgs/msg/TactileArray', False),
    ('/joint_states', 'sensor_msgs/msg/JointState', False),
    ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', False),
)
# The e-skin's rays: only with record_proximity (what the memory pool is built from).
PROXIMITY_TOPIC = ('/paip/proximity', 'paip_msgs/msg/ProximityArray', False)
# What the summary itself reads. Without a bag the supervisor subscribes to these alone: the
# 240 Hz arm state and the 120 Hz skin cost it 40 % of a core in rclpy's executor (py-spy, two
# E3 episodes side by side), CPU the rest of the loop lacked on this 2-core machine.
SUMMARY_TOPICS = frozenset({'/paip/sim/episode', '/paip/objects', '/paip/planner/stats',
                            '/diagnostics'})


def qos_for(transient_local: bool) -> QoSProfile:
    """Reliable; transient local for the latched topics so late joiners get the last one."""
    qos = QoSProfile(depth=1 if transient_local else 50,
                     reliability=ReliabilityPolicy.RELIABLE)
    if transient_local:
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos


class EpisodeSupervisor(PaipNode):
    """Drives one episode through the Reach action and reports how it went."""

    def __init__(self) -> None:
        super().__init__('episode_supervisor')
        self.params = declare_parameters(self, PARAMETERS)
        self.summary = EpisodeSummary()
        self.sequencer: TargetSequencer | None = None
        self.episode: EpisodeStatus | None = None
        self.last_objects_cdr: bytes | None = None
        self.stats_count = 0
        self.controller_activity = ControllerActivity()
        self.skin_frames = SkinFrameCount()
        self.lockstep = (0, 0)   # the bridge's (time-outs, expired waits) this episode
        self.start_sim_s: float | None = None
        self.start_wall = time.monotonic()
        self.goal_handle = None
        self.active_index: int | None = None
        self.done = False
        self.recorded_topics = RECORDED_TOPICS + (
            (PROXIMITY_TOPIC,) if self.params.record_proximity else ())
        self.recorder = self._open_recorder()
        self.reach = ActionClient(self, Reach, '/paip/reach')
        for topic, type_name, latched in self.recorded_topics:
            if self.recorder is None and topic not in SUMMARY_TOPICS:
                continue
            self.create_subscription(
                message_class(type_name), topic,
                lambda cdr, t=topic: self._on_raw(t, cdr), qos_for(latched), raw=True)
        self.create_timer(1.0 / self.params.tick_rate_hz, self._tick)

    # --- inputs -----------------------------------------------------------------------------
    def _open_recorder(self) -> BagRecorder | None:
        if not self.params.bag_path:
            return None
        topics = {topic: type_name for topic, type_name, _ in self.recorded_topics}
        return BagRecorder(self.params.bag_path, topics, self.params.bag_storage)

    def _on_raw(self, topic: str, cdr: bytes) -> None:
        if self.recorder is not None and not self.done:
            self.recorder.write(topic, self.get_clock().now().nanoseconds, cdr)
        if topic == '/paip/sim/episode':
            self._on_episode(deserialize_message(cdr, EpisodeStatus))
        elif topic == '/paip/objects':
            self.last_objects_cdr = cdr
        elif topic == '/paip/planner/stats' and not self.done:
            self.stats_count += 1
        elif topic == '/diagnostics' and self.start_sim_s is not None and not self.done:
            self._on_diagnostics(deserialize_message(cdr, DiagnosticArray))

    def _on_diagnostics(self, array: DiagnosticArray) -> None:
        for sample in controller_samples(array):
            self.controller_activity.add(*sample)
        for counts in perception_counts(array):
            self.skin_frames.add(*counts)
        for counts in lockstep_counts(array):
            self.lockstep = counts

    def _on_episode(self, status: EpisodeStatus) -> None:
        if self.episode is None or status.episode != self.episode.episode:
            self.sequencer = TargetSequencer([(p.x, p.y) for p in status.targets])
        self.episode = status
        self.sequencer.update_reached(list(status.targets_reached))

    # --- the loop ---------------------------------------------------------------------------
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _tick(self) -> None:
        if self.done:
            return
        if self.episode is None or not self.reach.server_is_ready():
            if time.monotonic() - self.start_wall > self.params.ready_timeout_s:
                self._finish('graph_not_ready')
            else:
                self.get_logger().info('waiting for the simulator and the planner',
                                       throttle_duration_sec=5.0)
            return
        if self.start_sim_s is None:
            self.start_sim_s = self._now_s()
            self.get_logger().info(f'episode started with {len(self.sequencer.targets)} '
                                   'target(s)')
        if self.episode.catastrophic:
            self._finish('catastrophic')
        elif self.episode.success:
            self._finish('success')
        elif self._now_s() - self.start_sim_s > self.params.episode_budget_s:
            self._finish('timeout')
        else:
            self._advance_target()

    def _advance_target(self) -> None:
        index = self.sequencer.next_index()
        if index is None:
            self._finish('success' if all(self.sequencer.reached) else 'unreachable')
        elif index != self.active_index:
            self._send_goal(index)

    def _send_goal(self, index: int) -> None:
        x, y = self.sequencer.targets[index]
        goal = Reach.Goal(target=PointStamped())
        goal.target.header.frame_id = 'world'
        goal.target.header.stamp = self.get_clock().now().to_msg()
        goal.target.point.x, goal.target.point.y = x, y
        goal.tolerance_m = float(self.episode.tolerance_m)
        self.active_index = index
        self.get_logger().info(f'target {index}: reach ({x:.3f}, {y:.3f})')
        future = self.reach.send_goal_async(goal)
        future.add_done_callback(lambda f, i=index: self._on_goal_accepted(f, i))

    def _on_goal_accepted(self, future, index: int) -> None:
        handle = future.result()
        if not handle.accepted:
            self.get_logger().warn(f'target {index}: the planner refused the goal')
            self.sequencer.abandon(index)
            return
        self.goal_handle = handle
        handle.get_result_async().add_done_callback(
            lambda f, i=index: self._on_result(f, i))

    def _on_result(self, future, index: int) -> None:
        response = future.result()
        result = response.result
        if response.status == GoalStatus.STATUS_SUCCEEDED and result.success:
            self.get_logger().info(f'target {index}: planner reports reached')
            return
        if self.done or index != self.active_index:
            return
        self.get_logger().warn(f'target {index}: given up ({result.reason})')
        self.sequencer.abandon(index)
        self.active_index = None

    # --- the end ----------------------------------------------------------------------------
    def _finish(self, outcome: str) -> None:
        self.done = True
        if self.goal_handle is not None:
            self.goal_handle.cancel_goal_async()
        self.summary = self._summarise(outcome)
        self.get_logger().info('episode over\n' + self.summary.describe())
        if self.params.result_file:
            path = pathlib.Path(self.params.result_file)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self.summary.to_dict(), indent=2))
        self.close()
        if self.params.shutdown_when_done:
            self.context.try_shutdown()

    def _summarise(self, outcome: str) -> EpisodeSummary:
        sim_time = self._now_s() - self.start_sim_s if self.start_sim_s is not None else 0.0
        status = self.episode or EpisodeStatus()
        success = outcome == 'success' and bool(status.success or all(status.targets_reached))
        return EpisodeSummary(
            success=success and not status.catastrophic, catastrophic=status.catastrophic,
            outcome=outcome, events=list(status.events),
            targets_reached=list(self.sequencer.reached) if self.sequencer else [],
            sim_time_s=sim_time, wall_time_s=time.monotonic() - self.start_wall,
            replan_hz=self.stats_count / sim_time if sim_time > 0 else 0.0,
            replans=self.stats_count, max_contact_force_n=status.max_contact_force_n,
            body_guard_s=self.controller_activity.body_guard_s,
            body_guard_max_force_n=self.controller_activity.body_guard_max_force_n,
            body_yield_s=self.controller_activity.body_yield_s,
            backoff_s=self.controller_activity.backoff_s,
            tactile_frames=self.skin_frames.frames,
            tactile_frames_missed=self.skin_frames.missed,
            lockstep_timeouts=self.lockstep[0], lockstep_resyncs=self.lockstep[1],
            distance_to_target_m=float(status.distance_to_target_m) if self.episode else -1.0,
            objects=self._object_reports())

    def _object_reports(self) -> list[ObjectReport]:
        if self.last_objects_cdr is None:
            return []
        pool = deserialize_message(self.last_objects_cdr, ObjectArray)
        return [ObjectReport(id=o.id, state=STATE_NAMES.get(o.state, str(o.state)),
                             theta=[float(v) for v in o.theta], operable=o.operable,
                             operational_cost=o.operational_cost, samples=o.sample_count)
                for o in pool.objects]

    def close(self) -> None:
        """Finish the bag, once."""
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None


def main(args: list[str] | None = None) -> int:
    """Entry point of ``episode_supervisor``."""
    return run_node(EpisodeSupervisor, args)


if __name__ == '__main__':
    sys.exit(main())
