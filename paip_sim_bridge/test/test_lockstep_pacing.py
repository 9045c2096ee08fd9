"""Lockstep at a real-time factor: every step waits for its answer, and never runs ahead."""
import time

from rosgraph_msgs.msg import Clock
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

RTF = 0.5


def test_paced_lockstep_never_runs_ahead_of_the_real_time_factor(ros_graph):
    ros_graph.start_executable('paip_sim_bridge', 'sim_bridge', params={
        'object_count': 1, 'proximity_rays': 32, 'mode': 'lockstep', 'real_time_factor': RTF})
    effort = ros_graph.publisher(Float64MultiArray, '/paip/effort_command')
    answered = []

    def answer(state: JointState) -> None:  # an instant controller: zero torque, every state
        effort.publish(Float64MultiArray(data=[0.0] * len(state.name)))
        answered.append(state.header.stamp.sec + state.header.stamp.nanosec * 1e-9)

    ros_graph.node.create_subscription(JointState, '/joint_states', answer, 10)
    ros_graph.wait_for_subscribers('/paip/effort_command', timeout=30.0)
    clock = ros_graph.subscribe(Clock, '/clock', qos_profile_sensor_data)
    clock.wait_for(count=10, timeout=30.0)
    sim0, wall0 = answered[-1], time.monotonic()
    # it advances when every state is answered (however slowly a loaded machine answers) ...
    ros_graph.wait_until(lambda: answered[-1] - sim0 >= 1.0, timeout=120.0,
                         what='one second of sim time in answered steps')
    sim_elapsed, wall_elapsed = answered[-1] - sim0, time.monotonic() - wall0
    # ... and never faster than the real-time factor allows
    assert sim_elapsed <= RTF * wall_elapsed * 1.05 + 0.05
