"""The impedance_controller executable in a real ROS graph, fed hand-made joint states.

These tests check the node's contract on its inputs (what the bridge itself never sends):
one command per valid joint state, in /joint_states order, and nothing from garbage.
The closed loop with the real bridge is in test_with_bridge.py.
"""
import math

import numpy as np
import pytest
from control_sim import BASE_XYZ, HOME
from diagnostic_msgs.msg import DiagnosticArray
from paip_control.kinematics import ArmModel
from ros_helpers import publish_until
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

NAMES = [f'lbr_iiwa_joint_{i}' for i in range(1, 8)]
pytestmark = pytest.mark.integration


def joint_state(t_s, names=NAMES, q=HOME, qd=None):
    msg = JointState()
    msg.header.stamp.sec = int(t_s)
    msg.header.stamp.nanosec = int(round((t_s - int(t_s)) * 1e9))
    msg.name = list(names)
    msg.position = [float(v) for v in q]
    msg.velocity = [0.0] * len(q) if qd is None else [float(v) for v in qd]
    return msg


def test_one_command_per_valid_state_and_none_from_garbage(ros_graph):
    node = ros_graph.start_executable('paip_control', 'impedance_controller',
                                      params={'tactile_timeout_s': 0.0})
    commands = ros_graph.subscribe(Float64MultiArray, '/paip/effort_command')
    diagnostics = ros_graph.subscribe(DiagnosticArray, '/diagnostics')
    pub = ros_graph.publisher(JointState, '/joint_states')
    ros_graph.wait_for_subscribers('/joint_states', timeout=30.0)
    ros_graph.wait_for_publishers('/paip/effort_command', timeout=30.0)

    # Again until answered; the repeats carry the same stamp, which the node refuses.
    publish_until(ros_graph, pub, joint_state(1.0), lambda: bool(commands.messages))
    first = commands.wait_for(1, timeout=15.0)[0]
    model = ArmModel(base_xyz=BASE_XYZ)
    try:
        gravity = model.gravity(HOME)
    finally:
        model.close()
    # At rest on its own reference the command is gravity compensation, joint by joint.
    np.testing.assert_allclose(first.data, gravity, atol=0.5)

    # Reversed name order: the command comes back in the message's order.
    pub.publish(joint_state(1.0 + 1 / 240, names=NAMES[::-1], q=HOME[::-1]))
    second = commands.wait_for(2, timeout=10.0)[1]
    np.testing.assert_allclose(second.data, np.asarray(first.data)[::-1], atol=0.5)

    bad = [joint_state(1.1, q=[math.nan] + list(HOME[1:])),
           joint_state(1.2, names=NAMES[:6], q=HOME[:6]),
           joint_state(1.3, qd=[0.0] * 3),
           joint_state(0.9)]                     # older than the last state: out of order
    for msg in bad:
        pub.publish(msg)
    ros_graph.wait_until(lambda: 'not finite' in node.output()
                         and 'not after' in node.output(), 10.0, 'warnings on bad input')
    pub.publish(joint_state(2.0))
    commands.wait_for(3, timeout=10.0)
    assert len(commands.messages) == 3                 # nothing from the four bad ones
    status = diagnostics.wait_for(1, timeout=10.0)[-1].status[0]
    assert status.name == 'impedance_controller'
    assert status.message in ('HOLD', 'TRACK')


def test_refuses_a_wrong_robot_description(ros_graph):
    node = ros_graph.start_executable('paip_control', 'impedance_controller',
                                      params={'robot_base_xyz': [0.5, 0.0]})
    ros_graph.wait_until(lambda: node.returncode is not None, 30.0, 'the node to exit')
    assert node.returncode == 2
    assert 'robot_base_xyz' in node.output()
