"""tactile_estimator in the real loop: sim_bridge (lockstep) + impedance_controller.

All three start from their installed executables. The arm pushes straight ahead (+y) from its
home pose, against a light movable box in stop-and-go legs of 4 cm (the controller accelerates
and brakes at every leg, which varies the push speed, so c and f separate), and against a fixed
box in one continuous leg. The light box's legs are pushed again, after a retreat, while its
estimate has not converged (push_until_modelled). The skin force noise is 0.2 N (the bridge's
tactile_noise_n). The controller is given force_limit_n = 35 N and max_planar_force_n = 35 N,
above theta_max's f = 20 N, so that a fixed object can be proven inoperable by force (see
estimator.py), and end_press_rate_m_s = 0, so that each leg really stops (pressing on past a
plan's end is for reaching a goal, and would turn the stops into one long push). Judged against
/paip/sim/ground_truth: the pool classifies each box correctly, and the light box's converged k
within 40 %, f within 35 % and c within 0.5 to 2.5 times the truth (the loop's estimate is
biased and varies from run to run: see the test).
"""
import pathlib

import numpy as np
import pytest

from paip_bringup.ros_messages import path_msg, stamp_seconds
from nav_msgs.msg import Odometry, Path
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from paip_msgs.msg import InteractionObject, ObjectArray, TactileArray

pytestmark = pytest.mark.integration

HERE = pathlib.Path(__file__).resolve().parent
CONFIG = HERE.parent / 'config' / 'paip_perception.yaml'
CONTROL_CONFIG = HERE.parents[1] / 'paip_control' / 'config' / 'paip_control.yaml'
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
FORCE_LIMIT_N = 35.0
LEG_ENDS_Y = [0.20, 0.24, 0.28, 0.32, 0.36, 0.40]
X = 0.575
MAX_PUSH_ROUNDS = 3


def stamp_s(msg):
    return stamp_seconds(msg.header.stamp)


def start_loop(ros_graph, scenario):
    ros_graph.start_executable('paip_sim_bridge', 'sim_bridge', params={
        'scenario_file': str(HERE / 'scenarios' / scenario), 'mode': 'lockstep',
        'tactile_noise_n': 0.2})
    ros_graph.start_executable('paip_control', 'impedance_controller',
                               params_file=CONTROL_CONFIG,
                               params={'plan_timeout_s': 0.0, 'force_limit_n': FORCE_LIMIT_N,
                                       'max_planar_force_n': FORCE_LIMIT_N,
                                       # the legs' stops are the designed excitation: the
                                       # controller must not press on past each leg's end
                                       'end_press_rate_m_s': 0.0})
    ros_graph.start_executable('paip_perception', 'tactile_estimator', params_file=CONFIG,
                               params={'use_sim_time': True})
    topics = {
        'odom': ros_graph.subscribe(Odometry, '/paip/ee_odom', 10),
        'tactile': ros_graph.subscribe(TactileArray, '/paip/tactile', 500),
        'objects': ros_graph.subscribe(ObjectArray, '/paip/objects', LATCHED),
        'truth': ros_graph.subscribe(ObjectArray, '/paip/sim/ground_truth', LATCHED),
    }
    # one plan publisher for every leg and retreat, matched before the first: a publisher made
    # per call may publish before it has matched the controller, and that plan is lost
    topics['plan'] = ros_graph.publisher(Path, '/paip/plan')
    ros_graph.wait_until(lambda: topics['plan'].get_subscription_count() >= 1, 60.0,
                         'the plan publisher matching the controller')
    ros_graph.wait_for_subscribers('/paip/tactile', count=2, timeout=60.0)
    topics['odom'].wait_for(1, timeout=60.0)
    topics['objects'].wait_for(1, timeout=60.0)
    return topics


def pool_object(msg):
    """The pool object the arm has worked on (most interaction pairs), or None."""
    touched = [o for o in msg.objects if o.state != InteractionObject.UNMODELLED]
    return max(touched, key=lambda o: o.sample_count) if touched else None


def push_legs(ros_graph, topics, stop=None, leg_s=1.4, legs=LEG_ENDS_Y):
    """Drive the plan leg by leg, each leg leg_s of sim time (or until stop()).

    Each leg starts where the previous one ended, not at the end effector: pushing about
    20 N against a 300 N/m impedance the EE lags its reference by some 7 cm, and a leg
    started at the EE would throw the reference back and break the contact.
    """
    pub = topics['plan']
    start_y = topics['odom'].latest.pose.pose.position.y
    for end_y in legs:
        start_t = stamp_s(topics['odom'].latest)
        pub.publish(path_msg([(X, start_y), (X, end_y)]))

        def leg_done(start_t=start_t, leg_s=leg_s):
            return ((stop is not None and stop())
                    or stamp_s(topics['odom'].latest) - start_t > leg_s)

        ros_graph.wait_until(leg_done, 240.0, f'the push leg to y = {end_y}')
        if stop is not None and stop():
            return
        start_y = end_y


def first_pool_after(topics, after_s):
    """The pool object of the first /paip/objects stamped at or after after_s (sim time)."""
    msg = topics['objects'].wait_for(1, timeout=30.0, predicate=lambda m: stamp_s(m) >= after_s)
    return pool_object(msg[0])


def push_until_modelled(ros_graph, topics):
    """The legs, then back to the first leg's end and the legs again, until theta converges.

    Returns (the pool object once modelled, or after MAX_PUSH_ROUNDS, rounds pushed). The
    pool's claim is about a converged estimate (Tr(P) <= T_conf), and a perception push goes
    on until the object is modelled too (paip_planner). One round converges in nearly every
    run (Tr(P) about 25); CI of fe05b62 (2026-12-25) once ended it at Tr(P) 217 with c 0 +- 14
    and f 6.0 +- 0.45, an estimate the pool itself did not trust, which this test then held to
    the truth. Going back keeps the touch's reference (same direction, interaction.py), so the
    rounds add up to one estimate.
    """
    legs, rounds = LEG_ENDS_Y, 0
    while True:
        push_legs(ros_graph, topics, legs=legs)
        rounds += 1
        obj = first_pool_after(topics, stamp_s(topics['odom'].latest))
        modelled = obj is not None and obj.state == InteractionObject.MODELLED
        if modelled or rounds == MAX_PUSH_ROUNDS:
            return obj, rounds
        back_to(ros_graph, topics, LEG_ENDS_Y[0])
        legs = LEG_ENDS_Y[1:]


def back_to(ros_graph, topics, y_m):
    """Retreat along -y to y_m: the box springs back after the arm until friction holds it."""
    start_y = topics['odom'].latest.pose.pose.position.y
    topics['plan'].publish(path_msg([(X, start_y), (X, y_m)]))
    ros_graph.wait_until(lambda: topics['odom'].latest.pose.pose.position.y < y_m + 0.005,
                         240.0, f'the retreat to y = {y_m}')


def test_light_box_is_modelled_operable_with_theta_near_the_truth(ros_graph):
    topics = start_loop(ros_graph, 'perception_light_box.yaml')
    obj, rounds = push_until_modelled(ros_graph, topics)
    truth = topics['truth'].latest.objects[0]
    assert truth.operable and not truth.fixed
    true_theta = np.array(truth.theta)
    est = np.array(obj.theta)
    std = np.sqrt(np.diag(np.array(obj.covariance).reshape(3, 3)))
    report = (f'estimated {est.round(2)} +- {std.round(2)}, true {true_theta}, '
              f'n {obj.sample_count}, Tr(P) {obj.trace:.1f}, {rounds} round(s) of legs')
    print(report)
    assert obj.state == InteractionObject.MODELLED, report
    assert obj.operable, report
    assert np.hypot(obj.centroid.x - truth.pose.position.x,
                    obj.centroid.y - truth.pose.position.y) < 0.05, report
    rel = np.abs(est - true_theta) / true_theta
    # Measured (true k 100 N/m, c 40 N s/m, f 4 N), each run with a posterior std far below
    # the spread between runs (c: 3 to 7):
    # - nine runs alone (2026-12-12/13): k 73 to 93, c 44 to 63, f 4.1 to 5.2;
    # - seven runs on 981af1d (2026-12-16), four of them beside three busy processes:
    #   k 81 to 95, c 36 to 58, f 4.1 to 4.9;
    # - one run inside the whole suite on a loaded machine: k 69.9, c 80.6, f 4.21;
    # - CI of fe05b62 (2026-12-25): k 84.9, c 0 +- 13.6, f 6.0 at Tr(P) 217 after one round,
    #   not converged, c left to its prior; 21 runs of 2026-12-25 (alone, beside 2 and 6 busy
    #   processes, with the bridge, controller or estimator stopped 0.3 to 0.8 s every 1 to
    #   1.5 s, legs of 1 to 4 s, inside the package suites) never repeated it: k 84 to 95,
    #   c 42 to 62, f 4.1 to 4.5, Tr(P) 14 to 25, all in one round.
    # The box's inertia m a is not in the model and the legs' accelerations correlate with
    # the speed, so c absorbs it and k, f shift; how much depends on where each leg starts,
    # which the box's spring-back during the stops and the test's own timing vary from run
    # to run. The bounds catch a broken estimate (a missing or wrong term gives c near 0 or
    # k, f far off; a stall taken for an estimate gives huge values); the bias is a known
    # limitation (paip_perception/README.md), not a target this test pretends is met.
    assert rel[0] <= 0.4 and rel[2] <= 0.35, report            # k and f
    assert 0.5 <= est[1] / true_theta[1] <= 2.5, report         # c
    moved_m = truth.pose.position.y - 0.30
    assert moved_m > 0.05          # it was really pushed
    # the displacement the skin saw: the box's spring pulls it back between the legs, mostly
    # against the arm (seen), partly after contact is lost (not seen)
    pushed = f'{report}, pushed ({obj.displacement.x:.3f}, {obj.displacement.y:.3f}) m'
    assert abs(obj.displacement.x) < 0.02, pushed
    assert moved_m - 0.02 <= obj.displacement.y <= moved_m + 0.06, pushed


def test_fixed_box_is_flagged_inoperable_before_the_force_limit(ros_graph):
    topics = start_loop(ros_graph, 'perception_fixed_box.yaml')

    def flagged():
        obj = pool_object(topics['objects'].latest)
        return obj is not None and not obj.operable

    # one continuous leg: the reference runs on into the box, the force ramps up steadily
    push_legs(ros_graph, topics, stop=flagged, leg_s=15.0, legs=[0.40])
    msgs = topics['objects'].wait_for(1, timeout=30.0, predicate=lambda m: pool_object(m)
                                      is not None and not pool_object(m).operable)
    first = msgs[0]
    obj = pool_object(first)
    truth = topics['truth'].latest.objects[0]
    assert truth.fixed and not truth.operable
    assert obj.state == InteractionObject.MODELLED and obj.operational_cost == 1.0
    before = [e.normal_force_n for m in topics['tactile'].messages
              if stamp_s(m) <= stamp_s(first) for e in m.elements]
    print(f'peak skin force before the inoperable flag: {max(before, default=0.0):.1f} N')
    assert before and max(before) < FORCE_LIMIT_N
