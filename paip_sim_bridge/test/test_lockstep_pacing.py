"""Lockstep at a real-time factor: every step waits for its answer, and never runs ahead."""
import time

import numpy as np
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

RTF = 0.5
# Deep queues on the probe: a CI run beside other work stalled the test process for up to 4 s
# while the bridge stepped on its lockstep time-out; a reader queue of 10 then dropped states,
# and the gap looked like a skipped step (2026-12-21)
PROBE_DEPTH = 1000
BEST_EFFORT_DEEP = QoSProfile(depth=PROBE_DEPTH, reliability=ReliabilityPolicy.BEST_EFFORT)


def _answer_every_state(ros_graph) -> list[float]:
    """An instant controller: zero torque for every joint state; the stamps it answered."""
    effort = ros_graph.publisher(Float64MultiArray, '/paip/effort_command')
    answered = []

    def answer(state: JointState) -> None:
        effort.publish(Float64MultiArray(data=[0.0] * len(state.name)))
        answered.append(state.header.stamp.sec + state.header.stamp.nanosec * 1e-9)

    ros_graph.node.create_subscription(JointState, '/joint_states', answer, PROBE_DEPTH)
    ros_graph.wait_for_subscribers('/paip/effort_command', timeout=30.0)
    return answered


def _stamps(messages, of) -> np.ndarray:
    return np.array([of(m).sec + of(m).nanosec * 1e-9 for m in messages])


def test_paced_lockstep_never_runs_ahead_of_the_real_time_factor(ros_graph):
    ros_graph.start_executable('paip_sim_bridge', 'sim_bridge', params={
        'object_count': 1, 'proximity_rays': 32, 'mode': 'lockstep', 'real_time_factor': RTF})
    answered = _answer_every_state(ros_graph)
    clock = ros_graph.subscribe(Clock, '/clock', qos_profile_sensor_data)
    clock.wait_for(count=10, timeout=30.0)
    sim0, wall0 = answered[-1], time.monotonic()
    # it advances when every state is answered (however slowly a loaded machine answers) ...
    ros_graph.wait_until(lambda: answered[-1] - sim0 >= 1.0, timeout=120.0,
                         what='one second of sim time in answered steps')
    sim_elapsed, wall_elapsed = answered[-1] - sim0, time.monotonic() - wall0
    # ... and never faster than the real-time factor allows
    assert sim_elapsed <= RTF * wall_elapsed * 1.05 + 0.05


def test_clock_and_ee_odom_at_their_rates_while_every_step_is_answered(ros_graph):
    physics_hz, clock_hz, odom_hz = 240.0, 60.0, 120.0
    ros_graph.start_executable('paip_sim_bridge', 'sim_bridge', params={
        'object_count': 1, 'proximity_rays': 32, 'mode': 'lockstep', 'real_time_factor': 0.0,
        'clock_rate_hz': clock_hz, 'ee_odom_rate_hz': odom_hz})
    clock = ros_graph.subscribe(Clock, '/clock', BEST_EFFORT_DEEP)
    odom = ros_graph.subscribe(Odometry, '/paip/ee_odom', PROBE_DEPTH)
    answered = _answer_every_state(ros_graph)
    clock.wait_for(count=20, timeout=60.0)
    odom.wait_for(count=40, timeout=60.0)
    steps = np.diff(answered[-100:])
    clock_steps = np.diff(_stamps(clock.snapshot()[-15:], lambda m: m.clock))
    odom_steps = np.diff(_stamps(odom.snapshot()[-30:], lambda m: m.header.stamp))
    np.testing.assert_allclose(steps, 1.0 / physics_hz, atol=1e-6)     # no step skipped
    np.testing.assert_allclose(clock_steps, 1.0 / clock_hz, atol=1e-6)
    np.testing.assert_allclose(odom_steps, 1.0 / odom_hz, atol=1e-6)
