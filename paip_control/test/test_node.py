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


def start_controller(ros_graph):
    """The controller executable with this test's ends of its topics, once they match."""
    node = ros_graph.start_executable('paip_control', 'impedance_controller',
                                      params={'tactile_timeout_s': 0.0})
    commands = ros_graph.subscribe(Float64MultiArray, '/paip/effort_command')
    diagnostics = ros_graph.subscribe(DiagnosticArray, '/diagnostics')
    pub = ros_graph.publisher(JointState, '/joint_states')
    ros_graph.wait_for_subscribers('/joint_states', timeout=30.0)
    ros_graph.wait_for_publishers('/paip/effort_command', timeout=30.0)
    return node, commands, diagnostics, pub


def test_one_command_per_valid_state_and_none_from_garbage(ros_graph):
    node, commands, diagnostics, pub = start_controller(ros_graph)

    # Fresh states until one is answered: the first answers can be lost while the node's
    # command publisher has not yet matched this subscriber (and a repeated stamp is refused).
    stamps = iter(1.0 + i / 240 for i in range(10_000))
    ros_graph.publish_until(pub, lambda: joint_state(next(stamps)),
                            lambda: bool(commands.messages))
    first = commands.messages[0]
    model = ArmModel(base_xyz=BASE_XYZ)
    try:
        gravity = model.gravity(HOME)
    finally:
        model.close()
    # At rest on its own reference the command is gravity compensation, joint by joint (the
    # commanded tool tilt starts from the arm's own, tool down here, and slews from there).
    np.testing.assert_allclose(first.data, gravity, atol=0.5)

    # Reversed name order: the command comes back in the message's order. Answers arrive in
    # the order of the states (one reliable writer), so once this one is here, every answer
    # to the states before it is here too, and the count below is exact.
    pub.publish(joint_state(next(stamps), names=NAMES[::-1], q=HOME[::-1]))
    reversed_order = np.asarray(first.data)[::-1]
    commands.wait_for(1, timeout=10.0, predicate=lambda m: np.allclose(
        m.data, reversed_order, atol=0.5) and not np.allclose(m.data, first.data, atol=0.5))
    answered = len(commands.messages)

    bad = [joint_state(1.1, q=[math.nan] + list(HOME[1:])),   # not finite
           joint_state(1.2, names=NAMES[:6], q=HOME[:6]),      # a joint missing
           joint_state(1.3, qd=[0.0] * 3),                    # velocities too short
           joint_state(0.9)]                     # older than the last state: out of order
    for msg in bad:
        pub.publish(msg)
    ros_graph.wait_until(lambda: 'not finite' in node.output()
                         and 'not after' in node.output(), 10.0, 'warnings on bad input')
    pub.publish(joint_state(100.0))
    commands.wait_for(answered + 1, timeout=10.0)
    assert len(commands.messages) == answered + 1      # nothing from the four bad ones
    np.testing.assert_allclose(commands.messages[-1].data, gravity, atol=0.5)
    status = diagnostics.wait_for(1, timeout=10.0)[-1].status[0]
    assert status.name == 'impedance_controller'
    assert status.message in ('HOLD', 'TRACK')
    values = {kv.key: kv.value for kv in status.values}
    assert values['body_yield'] == 'False'     # at home, far from the cabinet's walls


def test_refuses_a_wrong_robot_description(ros_graph):
    node = ros_graph.start_executable('paip_control', 'impedance_controller',
                                      params={'robot_base_xyz': [0.5, 0.0]})
    ros_graph.wait_until(lambda: node.returncode is not None, 30.0, 'the node to exit')
    assert node.returncode == 2
    assert 'robot_base_xyz' in node.output()


def test_no_joint_states_is_a_start_before_the_first_and_a_fault_after(ros_graph):
    node, commands, diagnostics, pub = start_controller(ros_graph)
    # no bridge yet: STOPPED on /diagnostics, an INFO in the log, no warning
    diagnostics.wait_for(1, timeout=20.0, predicate=lambda m: m.status[0].message == 'STOPPED')
    ros_graph.wait_until(lambda: 'waiting for the first joint state' in node.output(), 10.0,
                         'the start-up INFO')
    assert 'no joint states for over' not in node.output()
    # states flow, then stop: that is a fault, and it warns
    stamps = iter(1.0 + i / 240 for i in range(10_000))
    ros_graph.publish_until(pub, lambda: joint_state(next(stamps)),
                            lambda: bool(commands.messages))
    ros_graph.wait_until(lambda: 'no joint states for over 1 s' in node.output(), 20.0,
                         'the warning once states stopped')
