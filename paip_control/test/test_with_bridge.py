"""The closed loop with the real bridge: sim_bridge (lockstep) + impedance_controller.

Both start from their installed executables; the bridge runs in lockstep, so every physics step
waits for the controller's answer and the run is deterministic whatever the machine's load.
Tracking is judged on the bridge's own /paip/ee_odom (not the controller's kinematics).
"""
import pathlib

import numpy as np
import pytest

from paip_bringup.episode import CONTROLLER_DIAGNOSTICS, named_statuses
from paip_bringup.ros_messages import path_msg, stamp_seconds
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry, Path
from paip_control.path_follower import project_onto_polyline
from paip_control.scenarios import bridge_params

from paip_msgs.msg import ObjectArray, TactileArray

SCENARIOS = pathlib.Path(__file__).resolve().parent / 'scenarios'
CONFIG = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'paip_control.yaml'
L_PATH = np.array([[0.575, 0.08], [0.575, 0.30], [0.46, 0.30]])
FORCE_LIMIT_N = 15.0
pytestmark = pytest.mark.integration


def stamp_s(msg):
    return stamp_seconds(msg.header.stamp)


def controller_status(msg) -> dict:
    """The controller's status in a /diagnostics array ({} when it holds none: the bridge
    publishes its own status there too)."""
    for status, values in named_statuses(msg, CONTROLLER_DIAGNOSTICS):
        return {'state': status.message} | values
    return {}


def last_controller_status(collector) -> dict:
    """The newest controller status the collector has received."""
    statuses = [controller_status(m) for m in collector.snapshot()]
    return [s for s in statuses if s][-1]


def start_loop(ros_graph, scenario):
    """Bridge + controller, running; returns the collectors."""
    ros_graph.start_executable('paip_sim_bridge', 'sim_bridge',
                               params=bridge_params(SCENARIOS / scenario, lockstep=True))
    ros_graph.start_executable('paip_control', 'impedance_controller', params_file=CONFIG,
                               params={'plan_timeout_s': 0.0, 'force_limit_n': FORCE_LIMIT_N})
    topics = {
        'odom': ros_graph.subscribe(Odometry, '/paip/ee_odom', 2000),
        'ref': ros_graph.subscribe(PointStamped, '/paip/control/reference', 2000),
        'tactile': ros_graph.subscribe(TactileArray, '/paip/tactile', 2000),
        'diag': ros_graph.subscribe(DiagnosticArray, '/diagnostics', 100),
        'truth': ros_graph.subscribe(ObjectArray, '/paip/sim/ground_truth', 10),
    }
    ros_graph.wait_for_subscribers('/paip/plan', timeout=60.0)
    # The loop runs once the controller answers the bridge's states.
    topics['ref'].wait_for(1, timeout=60.0)
    topics['odom'].wait_for(1, timeout=30.0)
    return topics


def run_l_path(ros_graph, topics, sim_seconds):
    pub = ros_graph.publisher(Path, '/paip/plan')
    start = stamp_s(topics['odom'].latest)
    # Again until the controller reports TRACK: the same plan again is a seamless switch.
    ros_graph.publish_until(pub, path_msg(L_PATH),
                            lambda: any(controller_status(m).get('state') == 'TRACK'
                                        for m in topics['diag'].messages), what='TRACK')

    def done(_msg):
        odom = topics['odom'].latest
        return odom is not None and stamp_s(odom) - start > sim_seconds

    ros_graph.wait_until(lambda: done(None), 240.0, f'{sim_seconds} s of sim time')
    return start


def tracking_errors(topics, start):
    """(reference error, distance to the L path) of every odometry sample after start."""
    refs = {round(stamp_s(m), 6): np.array([m.point.x, m.point.y]) for m in topics['ref'].messages}
    ref_err, path_err = [], []
    for m in topics['odom'].messages:
        t = stamp_s(m)
        if t <= start:
            continue
        x = np.array([m.pose.pose.position.x, m.pose.pose.position.y])
        if round(t, 6) in refs:
            ref_err.append(np.linalg.norm(refs[round(t, 6)] - x))
        path_err.append(np.linalg.norm(project_onto_polyline(L_PATH, x)[1] - x))
    return np.asarray(ref_err), np.asarray(path_err)


def max_tactile_force(topics):
    return max((e.normal_force_n for m in topics['tactile'].messages for e in m.elements),
               default=0.0)


def sustained_tactile_force(topics):
    """The largest strongest-contact force the skin reports in two frames running.

    A contact that starts on a new skin unit gives one frame of impulse: in the fixed box run
    the wrist, held at 10 N, slid onto unit 18 and one frame read 12.5 or 15.5 N (which one
    depends on which physics step the 120 Hz skin frame samples), the next 10.5 N. No
    controller can act on a step it has not yet seen; what it bounds is the force it keeps.
    """
    strongest = [max((e.normal_force_n for e in m.elements), default=0.0)
                 for m in topics['tactile'].messages]
    return max((min(a, b) for a, b in zip(strongest, strongest[1:])), default=0.0)


def test_empty_cabinet_l_path_tracked_under_5_mm_rms_and_stops_at_the_end(ros_graph):
    topics = start_loop(ros_graph, 'empty_cabinet.yaml')
    start = run_l_path(ros_graph, topics, sim_seconds=10.0)
    ref_err, path_err = tracking_errors(topics, start)
    assert len(ref_err) > 500       # the probe may drop some under load; enough to judge
    assert np.sqrt(np.mean(ref_err ** 2)) < 0.005
    assert np.sqrt(np.mean(path_err ** 2)) < 0.005
    final = topics['odom'].latest.pose.pose
    assert np.hypot(final.position.x - 0.46, final.position.y - 0.30) < 0.005
    assert abs(final.position.z - 0.10) < 0.005
    speed = np.linalg.norm([topics['odom'].latest.twist.twist.linear.x,
                            topics['odom'].latest.twist.twist.linear.y])
    assert speed < 0.005
    status = last_controller_status(topics['diag'])
    assert status['state'] == 'HOLD' and status['reason'] == 'at end of plan'
    assert abs(float(status['tool_tilt_rad'])) < 1e-3   # the package default: tool down


def test_light_box_is_pushed_under_the_force_limit(ros_graph):
    topics = start_loop(ros_graph, 'light_box.yaml')
    initial = topics['truth'].wait_for(1, timeout=30.0)[0].objects[0].pose.position
    run_l_path(ros_graph, topics, sim_seconds=10.0)
    box = topics['truth'].latest.objects[0].pose.position
    assert initial.x - box.x > 0.05                 # pushed along -x by the second leg
    assert 0.0 < sustained_tactile_force(topics) < FORCE_LIMIT_N
    assert max_tactile_force(topics) < 1.25 * FORCE_LIMIT_N


def test_fixed_box_is_never_pressed_beyond_the_force_limit(ros_graph):
    topics = start_loop(ros_graph, 'fixed_box.yaml')
    run_l_path(ros_graph, topics, sim_seconds=8.0)
    sustained = sustained_tactile_force(topics)
    assert 3.0 < sustained < FORCE_LIMIT_N          # it pressed, but never beyond the limit
    assert max_tactile_force(topics) < 1.25 * FORCE_LIMIT_N   # onset impulses stay small too
    states = {controller_status(m).get('state') for m in topics['diag'].messages}
    assert states & {'HOLD', 'BACKOFF'}
    odom = topics['odom'].latest.pose.pose.position
    assert odom.x < 0.70                            # it did not get through the box


def test_replanning_at_50_hz_is_seamless_and_a_stale_plan_holds(ros_graph):
    """The planner's rhythm: the same plan again every 20 ms, each from where the arm is."""
    ros_graph.start_executable('paip_sim_bridge', 'sim_bridge',
                               params=bridge_params(SCENARIOS / 'empty_cabinet.yaml'))
    ros_graph.start_executable('paip_control', 'impedance_controller', params_file=CONFIG,
                               params={'plan_timeout_s': 0.5})
    refs = ros_graph.subscribe(PointStamped, '/paip/control/reference', 1000)
    diag = ros_graph.subscribe(DiagnosticArray, '/diagnostics', 100)
    odom = ros_graph.subscribe(Odometry, '/paip/ee_odom', 10)
    ros_graph.wait_for_subscribers('/paip/plan', timeout=60.0)
    refs.wait_for(1, timeout=60.0)
    odom.wait_for(1, timeout=30.0)
    pub = ros_graph.publisher(Path, '/paip/plan')
    start = stamp_s(refs.latest)
    replans = 0
    while stamp_s(refs.latest) - start < 3.0:       # 3 s of sim time, replanning meanwhile
        x = odom.latest.pose.pose.position
        pub.publish(path_msg([(x.x, x.y), *L_PATH[1:]]))   # each plan starts at the arm
        replans += 1
        seen = len(refs.messages)
        ros_graph.wait_until(lambda: len(refs.messages) > seen + 4, 30.0,  # noqa: B023
                             'the loop to run on')
    assert replans > 20
    stale = diag.wait_for(1, timeout=30.0, predicate=lambda m: controller_status(m).get('reason')
                          == 'plan stale')[0]
    stale_s = stamp_s(stale)
    ros_graph.wait_until(lambda: stamp_s(refs.latest) > stale_s + 0.5, 30.0, '0.5 s more')
    received = refs.snapshot()        # one copy: the subscriber keeps appending meanwhile
    stamps = np.array([stamp_s(m) for m in received])
    points = np.array([[m.point.x, m.point.y] for m in received])
    consecutive = np.isclose(np.diff(stamps), 1 / 240, atol=1e-6)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)[consecutive]
    assert steps.max() <= 0.05 / 240 + 1e-6          # never faster than the speed: no jump
    assert np.linalg.norm(points[-1] - L_PATH[0]) > 0.05           # went some way along
    assert np.linalg.norm(points[-1] - L_PATH[-1]) > 0.02          # held before the end
    final = points[stamps > stale_s + 0.25]            # slowed to rest in v / a = 0.2 s
    assert len(final) > 10 and np.ptp(final, axis=0).max() < 1e-9   # at rest: held
