"""The installed `sim_bridge` executable on a real ROS graph: topics, services, commands."""
import math
import queue
import threading
import time

import numpy as np
import pybullet as pb
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from paip_msgs.msg import EpisodeStatus, ObjectArray, ProximityArray, TactileArray
from paip_msgs.srv import LoadScenario
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from paip_sim_bridge.arm import HOME_JOINT_POSITIONS, Arm
from paip_sim_bridge.scenario import GeneratorConfig, generate

pytestmark = pytest.mark.integration

BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
FRONT = [0.575, 0.19]  # box face 2.8 cm in front of the last link at home
AWAY = [0.40, 0.50]


def scenario_file(tmp_path, xy, name='one_box', theta=(300.0, 50.0, 15.0), mass=2.0):
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump({
        'name': name,
        'objects': [{'shape': 'box', 'xy': list(xy), 'dims': [0.06, 0.06, 0.15],
                     'mass_kg': mass, 'theta': list(theta)}],
        'targets': [[0.70, 0.45, 0.10]]}))
    return str(path)


def stamp_s(msg) -> float:
    t = msg.clock if isinstance(msg, Clock) else msg.header.stamp
    return t.sec + 1e-9 * t.nanosec


def start_bridge(ros_graph, **params):
    return ros_graph.start_executable('paip_sim_bridge', 'sim_bridge', params=params)


def test_clock_proximity_ground_truth_and_scenario_services(ros_graph, tmp_path):
    start_bridge(ros_graph, scenario_file=scenario_file(tmp_path, FRONT), real_time_factor=1.0)
    clock = ros_graph.subscribe(Clock, '/clock', BEST_EFFORT)
    prox = ros_graph.subscribe(ProximityArray, '/paip/proximity')
    truth = ros_graph.subscribe(ObjectArray, '/paip/sim/ground_truth', LATCHED)
    first = clock.wait_for(1, timeout=30.0)[0]
    later = clock.wait_for(1, timeout=10.0,
                           predicate=lambda m: stamp_s(m) > stamp_s(first) + 0.2)[0]
    assert stamp_s(later) > stamp_s(first)
    near = prox.wait_for(1, timeout=10.0)[-1]
    ranges = np.asarray(near.ranges)
    assert len(ranges) == 128 and len(near.origins) == 3 * 128
    assert ranges.min() < 0.04 and np.sum(ranges < near.max_range_m) > 0
    gt = truth.wait_for(1, timeout=10.0)[-1]
    assert len(gt.objects) == 1 and gt.objects[0].operable
    np.testing.assert_allclose(gt.objects[0].theta, [300.0, 50.0, 15.0])
    assert len(gt.objects[0].footprint.points) == 4
    episode = ros_graph.subscribe(EpisodeStatus, '/paip/sim/episode', LATCHED)
    status = episode.wait_for(1, timeout=10.0)[-1]
    assert [(t.x, t.y, t.z) for t in status.targets] == [(0.70, 0.45, 0.10)]
    assert status.tolerance_m == 0.005 and not status.catastrophic and not status.success

    moved = ros_graph.call_service(LoadScenario, '/paip/sim/load_scenario',
                                   LoadScenario.Request(scenario_file=scenario_file(
                                       tmp_path, AWAY, 'away')))
    assert moved.success, moved.message
    prox.clear()
    prox.wait_for(5, timeout=10.0,
                  predicate=lambda m: np.all(np.asarray(m.ranges) == m.max_range_m))

    def load_seed(seed):
        response = ros_graph.call_service(LoadScenario, '/paip/sim/load_scenario',
                                          LoadScenario.Request(seed=seed, object_count=6,
                                                               fixed_probability=0.2,
                                                               inoperable_probability=0.3,
                                                               target_count=2))
        assert response.success and response.object_count == 6, response.message
        assert len(response.targets) == 2
        expected = generate(GeneratorConfig(seed=seed, object_count=6, fixed_probability=0.2,
                                            inoperable_probability=0.3, target_count=2))

        def at_rest_poses(msg):
            return len(msg.objects) == 6 and all(
                math.hypot(o.pose.position.x - e.xy[0], o.pose.position.y - e.xy[1]) < 2e-3
                for o, e in zip(msg.objects, expected.objects))
        truth.wait_for(1, timeout=10.0, predicate=at_rest_poses)
        return expected

    first_five = load_seed(5)
    load_seed(6)
    assert load_seed(5) == first_five
    reset = ros_graph.call_service(Trigger, '/paip/sim/reset', Trigger.Request())
    assert reset.success
    bad = ros_graph.call_service(LoadScenario, '/paip/sim/load_scenario',
                                 LoadScenario.Request(scenario_file=str(tmp_path / 'none.yaml')))
    assert not bad.success and 'cannot read' in bad.message
    other = tmp_path / 'other_workspace.yaml'
    other.write_text(yaml.safe_dump({'workspace_min_xy': [0.0, 0.0], 'workspace_max_xy': [1, 1],
                                     'targets': [[0.5, 0.5, 0.1]]}))
    refused = ros_graph.call_service(LoadScenario, '/paip/sim/load_scenario',
                                     LoadScenario.Request(scenario_file=str(other)))
    assert not refused.success and 'workspace' in refused.message


class PushController(Node):
    """Test-side controller: Cartesian impedance towards a goal moving at 0.1 m/s (sim time).

    It answers on its own thread, in the order the states came, the way a controller process
    would: a stall slept inside the subscription callback also held rclpy's executor, and the
    answers after it then came up to a second late (here, 2026-12-21).
    """

    def __init__(self, context, goal_y, stall_every_steps=0, stall_s=0.0, slow_after_stall_s=0.0):
        super().__init__('push_controller', context=context)
        self.stall_every_steps, self.stall_s = stall_every_steps, stall_s
        self.slow_after_stall_s = slow_after_stall_s
        self.stalled = False
        self.client = pb.connect(pb.DIRECT)
        self.arm = Arm(self.client)
        self.arm.reset(HOME_JOINT_POSITIONS)
        self.start = self.arm.ee_state().position.copy()
        self.goal_y = goal_y
        self.t0 = None
        self.states: queue.Queue = queue.Queue()
        self.pub = self.create_publisher(Float64MultiArray, '/paip/effort_command', 10)
        self.create_subscription(JointState, '/joint_states', self.states.put, 10)
        self.worker = threading.Thread(target=self.run, daemon=True)
        self.worker.start()

    def run(self):
        while (msg := self.states.get()) is not None:
            self.answer(msg)
        pb.disconnect(self.client)

    def answer(self, msg):
        t = stamp_s(msg)
        if self.stalled:
            time.sleep(self.slow_after_stall_s)   # the answer after the late one, slow too
        self.stalled = bool(self.stall_every_steps
                            and round(t * 240.0) % self.stall_every_steps == 0)
        if self.stalled:
            time.sleep(self.stall_s)   # a controller stalled past the bridge's time-out
        self.t0 = t if self.t0 is None else self.t0
        self.arm.set_state(np.asarray(msg.position), np.asarray(msg.velocity))
        goal = self.start.copy()
        goal[1] = min(self.goal_y, self.start[1] + 0.1 * (t - self.t0))
        self.pub.publish(Float64MultiArray(data=self.arm.impedance_torques(goal).tolist()))

    def close(self):
        """Stop answering (what is queued is dropped) and release PyBullet."""
        while not self.states.empty():
            self.states.get_nowait()
        self.states.put(None)
        self.worker.join(timeout=5.0)


def bridge_counts(diagnostics) -> list[tuple[int, int, int]]:
    """(level, lockstep_timeouts, lockstep_resyncs) of each `sim_bridge` status received."""
    counts = []
    for array in diagnostics.snapshot():
        for status in array.status:
            if status.name == 'sim_bridge':
                values = {kv.key: kv.value for kv in status.values}
                counts.append((status.level, int(values['lockstep_timeouts']),
                               int(values['lockstep_resyncs'])))
    return counts


def push_into_the_front_box(ros_graph, tmp_path, controller, lockstep_timeout_s):
    """Lockstep bridge + a test controller pushing the box at FRONT along +y; checks the push.

    Returns the bridge and its /diagnostics counts over the push (bridge_counts).
    """
    tactile = ros_graph.subscribe(TactileArray, '/paip/tactile')
    diagnostics = ros_graph.subscribe(DiagnosticArray, '/diagnostics')
    truth = ros_graph.subscribe(ObjectArray, '/paip/sim/ground_truth', LATCHED)
    ros_graph.add_node(controller)
    try:
        bridge = start_bridge(ros_graph, scenario_file=scenario_file(tmp_path, FRONT),
                              mode='lockstep', lockstep_timeout_s=lockstep_timeout_s,
                              diagnostics_rate_hz=20.0)
        pressed = tactile.wait_for(5, timeout=60.0, predicate=lambda m: any(
            e.normal_force_n > 2.0 for e in m.elements))[:5]
        strongest = [max(m.elements, key=lambda e: e.normal_force_n) for m in pressed]
        assert all(e.in_contact and e.link_name.startswith('lbr_iiwa_link_') for e in strongest)
        # the wrist meets the box's front face, so the skin's normal (from the object into the
        # skin) points back along -y from the first pressed frame on. (A test controller without
        # gravity compensation once let the wrist fall onto the box's edge and the shelf, and
        # the normals pointed anywhere: CI, 2026-12-21.)
        normals = np.array([[e.normal.x, e.normal.y, e.normal.z] for e in strongest])
        assert np.all(normals[:, 1] < -0.9), normals
        assert pressed[0].unit_count == 40   # 32 with rays + 8 contact-only on the elbow
        # generous: each step waits for this process's answer (12 to 18 s for the whole test
        # here, 2026-12-21)
        truth.wait_for(1, timeout=120.0, predicate=lambda m: m.objects[0].pose.position.y > 0.195)
        assert 'catastrophic' not in bridge.output()
        return bridge, bridge_counts(diagnostics)
    finally:
        controller.close()


def test_lockstep_push_gives_contact_forces(ros_graph, tmp_path):
    bridge, counts = push_into_the_front_box(ros_graph, tmp_path,
                                             PushController(ros_graph.context, goal_y=0.20),
                                     lockstep_timeout_s=30.0)
    assert 'no command answered' not in bridge.output()
    assert counts and counts[-1] == (DiagnosticStatus.OK, 0, 0)   # in step, and it says so


def test_a_controller_stalled_past_the_time_out_is_back_in_step(ros_graph, tmp_path):
    """After a time-out the late answer must not step the bridge again (lockstep.py).

    Taken as the answer to the newest state, it left every later command one step old, and
    this test's impedance law then hit the box at 921 N and knocked it out of the cabinet
    (CI, 2026-12-21, after test-process stalls; reproduced with these 0.8 s stalls).
    """
    # The time-out is 2 s, not the default 0.5: after a late answer the bridge waits that long
    # for the next one, and this process, loaded in CI, once took over 0.5 s (CI of 560aeed).
    stalling = PushController(ros_graph.context, goal_y=0.20, stall_every_steps=40, stall_s=3.0)
    bridge, counts = push_into_the_front_box(ros_graph, tmp_path, stalling,
                                             lockstep_timeout_s=2.0)
    assert 'no command answered' in bridge.output()   # the stalls did time out
    timeouts = [c[1] for c in counts]
    assert timeouts == sorted(timeouts) and timeouts[-1] >= 1, counts   # and were counted
    assert counts[-1][0] == DiagnosticStatus.WARN


def test_a_slow_answer_after_a_late_one_does_not_step_the_bridge_twice(ros_graph, tmp_path):
    """After a late answer the bridge waits its time-out for the next, and does not time out
    meanwhile (lockstep.py).

    It waited 0.1 s, and a time-out inside that wait dropped the late command and then the
    resync forgot the answers still owed. With a controller slower than 0.1 s after its late
    answer (a loaded CI machine) the bridge then had two or three states in flight, and the
    push's skin normals came out along x or the wrist hit the box at 570 N (CI and here,
    2026-12-21). 0.8 s is that slowness made certain; the 2 s time-out leaves 1.2 s for this
    process's own delays (over 0.5 s seen in CI between two answers).
    """
    slow = PushController(ros_graph.context, goal_y=0.20, stall_every_steps=40, stall_s=3.0,
                          slow_after_stall_s=0.8)
    bridge, _ = push_into_the_front_box(ros_graph, tmp_path, slow, lockstep_timeout_s=2.0)
    assert 'missed a state' not in bridge.output()


def test_malformed_effort_commands_are_refused(ros_graph, tmp_path):
    bridge = start_bridge(ros_graph, scenario_file=scenario_file(tmp_path, AWAY),
                          real_time_factor=1.0)
    joints = ros_graph.subscribe(JointState, '/joint_states')
    first = joints.wait_for(1, timeout=30.0)[0]
    q0 = np.asarray(first.position)
    pub = ros_graph.publisher(Float64MultiArray, '/paip/effort_command')
    ros_graph.wait_for_subscribers('/paip/effort_command')
    for _ in range(20):
        pub.publish(Float64MultiArray(data=[50.0, 50.0, 50.0]))
        pub.publish(Float64MultiArray(data=[float('nan')] + [50.0] * 6))
    ros_graph.wait_until(lambda: 'effort command rejected' in bridge.output(), 10.0,
                         'the rejection warning')
    t_sent = stamp_s(joints.latest)
    later = joints.wait_for(1, timeout=10.0, predicate=lambda m: stamp_s(m) > t_sent + 0.5)[0]
    assert np.max(np.abs(np.asarray(later.position) - q0)) < 1e-3
    assert np.max(np.abs(np.asarray(later.effort))) < 300.0
    pub.publish(Float64MultiArray(data=[1000.0] + [0.0] * 6))
    ros_graph.wait_until(lambda: 'clamped' in bridge.output(), 10.0, 'the clamping warning')


def test_refuses_bad_parameters(ros_graph):
    bridge = start_bridge(ros_graph, object_count=40)
    assert bridge.wait(timeout=30.0) == 2
    assert 'object_count' in bridge.output()
