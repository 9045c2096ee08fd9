"""The installed `tactile_estimator` node on a real DDS graph, fed by messages this test sends.

A box face is seen by proximity, then pushed with a known theta (synthetic contact data,
force noise 0.2 N): the pool must hold one object, MODELLED, theta within 10 %, and the grid
must show it. Bad input (NaN, mismatched arrays, out-of-order stamps) must leave the node
running. The reset service empties the pool.
"""
import itertools
import math
import pathlib
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from paip_msgs.msg import InteractionObject, ObjectArray, ProximityArray, TactileArray
from paip_msgs.msg import TactileElement

pytestmark = pytest.mark.integration

CONFIG = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'paip_perception.yaml'
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
THETA = (120.0, 15.0, 3.0)


def stamp(msg, t):
    msg.header.frame_id = 'world'
    msg.header.stamp.sec = int(t)
    msg.header.stamp.nanosec = int(round((t - int(t)) * 1e9)) % 1_000_000_000
    return msg


def proximity(t, xs, face_y, origin_y, nan=False, short=False):
    msg = stamp(ProximityArray(), t)
    n = len(xs)
    origins, dirs, ranges = [], [], []
    for x in xs:
        origins += [x, origin_y, 0.1]
        dirs += [0.0, 1.0, 0.0]
        ranges.append(min(face_y - origin_y, 0.05))
    if nan:
        ranges[0] = math.nan
    if short:
        ranges = ranges[:-1]
    msg.unit_ids = list(range(n))
    msg.origins, msg.directions, msg.ranges = origins, dirs, ranges
    msg.min_range_m, msg.max_range_m = 0.002, 0.05
    return msg


def odom(t, y, v):
    msg = stamp(Odometry(), t)
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = 0.5, y, 0.1
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.y = v
    return msg


def tactile(t, y, force):
    msg = stamp(TactileArray(), t)
    msg.unit_count = 32
    if force is not None:
        e = TactileElement(unit_id=3, link_name='lbr_iiwa_link_7', in_contact=True,
                           normal_force_n=float(force))
        e.contact_point.x, e.contact_point.y, e.contact_point.z = 0.5, y, 0.1
        e.normal.y = -1.0
        msg.elements = [e]
    return msg


def modelled_ok(msg):
    return (len(msg.objects) == 1 and msg.objects[0].state == InteractionObject.MODELLED
            and np.allclose(msg.objects[0].theta, THETA, rtol=0.10))


def test_node_builds_the_pool_from_pushes_and_survives_bad_input(ros_graph):
    # Queues on both sides deeper than the whole feed (723 frames a stream): this test is about
    # what the pool makes of the frames, so none may be lost, however loaded the machine
    # (CI beside a two-worker experiment: 23 pairs of the ~80 reached the node at depth 50/100).
    node = ros_graph.start_executable('paip_perception', 'tactile_estimator', params_file=CONFIG,
                                      params={'input_queue_depth': 1000})
    objects = ros_graph.subscribe(ObjectArray, '/paip/objects', LATCHED)
    grids = ros_graph.subscribe(OccupancyGrid, '/paip/observed_grid', LATCHED)
    prox_pub = ros_graph.publisher(ProximityArray, '/paip/proximity', 1000)
    odom_pub = ros_graph.publisher(Odometry, '/paip/ee_odom', 1000)
    tact_pub = ros_graph.publisher(TactileArray, '/paip/tactile', 1000)
    for topic in ('/paip/proximity', '/paip/ee_odom', '/paip/tactile'):
        ros_graph.wait_for_subscribers(topic, timeout=20.0)
    objects.wait_for(1, timeout=20.0)

    xs = np.linspace(0.48, 0.52, 12)
    # repeated, with later stamps each time, until seen: a frame sent before the node's reader
    # has matched is lost (RosGraph.publish_until); stamps stay below the bad ones' below
    stamps = (0.01 + 0.0005 * k for k in range(60))
    ros_graph.publish_until(prox_pub, lambda: proximity(next(stamps), xs, 0.30, 0.27),
                            lambda: any(len(m.objects) == 1 and m.objects[0].state
                                        == InteractionObject.UNMODELLED
                                        for m in objects.snapshot()),
                            timeout=10.0, what='the proximity frames seen as an object')

    # bad input: NaN ray, mismatched arrays, an out-of-order stamp
    prox_pub.publish(proximity(0.05, xs, 0.30, 0.27, nan=True))
    prox_pub.publish(proximity(0.06, xs, 0.30, 0.27, short=True))
    prox_pub.publish(proximity(0.001, xs, 0.30, 0.27))

    rng = np.random.default_rng(0)
    y, rate = 0.29, 240.0
    for i in range(720):
        t = 0.1 + i / rate
        v = 0.02 + 0.015 * math.sin(2 * math.pi * i / rate)
        y += v / rate
        force = None
        if y >= 0.30:
            dx = y - 0.30
            force = THETA[0] * dx + THETA[1] * v + THETA[2] + rng.normal(0.0, 0.2)
        odom_pub.publish(odom(t, y, v))
        tact_pub.publish(tactile(t, y, force))
        time.sleep(1.0 / rate)   # paced at the skin's own 240 Hz, as the bridge sends it
    try:
        # the pool after the whole push (78 pairs of 8 frames): the first modelled snapshot
        # comes at 31 pairs with Tr(P) 91, so the end state is what the asserts below judge
        msgs = objects.wait_for(1, timeout=20.0, predicate=lambda m: modelled_ok(m)
                                and m.objects[0].sample_count >= 70)
    except TimeoutError as error:
        last = [(o.state, list(np.round(o.theta, 2)), o.sample_count, round(o.trace, 2))
                for o in objects.messages[-1].objects] if objects.messages else []
        raise AssertionError(f'pool never modelled theta {THETA} within 10 % after the push; '
                             f'last pool '
                             f'(state, theta, samples, trace): {last}') from error
    obj = msgs[-1].objects[0]
    assert obj.operable and 0.0 < obj.operational_cost < 1.0
    assert obj.trace <= 25.0 and obj.sample_count >= 30
    assert obj.centroid.y > 0.32          # it moved with the push (face pushed ~6 cm)

    grid = grids.wait_for(1, timeout=10.0)[-1]
    assert (grid.info.width, grid.info.height) == (100, 100)
    data = np.array(grid.data, dtype=np.int8).reshape(100, 100)
    assert (data == 100).any() and (data == 0).any() and (data == -1).any()
    assert node.returncode is None
    assert 'dropped' in node.output()

    response = ros_graph.call_service(Trigger, '/paip/memory_pool/reset', Trigger.Request())
    assert response.success
    objects.wait_for(1, timeout=10.0, predicate=lambda m: len(m.objects) == 0)


def estimator_values(array):
    """The key/values of the `tactile_estimator` status, or None."""
    for status in array.status:
        if status.name == 'tactile_estimator':
            return {kv.key: kv.value for kv in status.values}
    return None


def frames_counted(diagnostics, stream):
    """A predicate: the node's diagnostics have counted a frame of ``stream`` (its reader is
    matched, so what the test sends from now on arrives)."""
    return lambda: any((estimator_values(a) or {}).get(f'{stream}_frames', '0') != '0'
                       for a in diagnostics.snapshot())


def test_diagnostics_count_the_skin_frames_the_stamps_show_missing(ros_graph):
    """60 skin frames at 120 Hz with 7 never sent: /diagnostics says 53 arrived, 7 missed.

    The queue is deep enough here that the node itself loses nothing, so the count must be
    exact; in the loop the same count shows frames the node's queues lost. The frames before
    them, on the same 120 Hz clock, are sent until one is counted: any lost before the node's
    reader matched lie before its first frame, where no gap counts them as missed.
    """
    ros_graph.start_executable('paip_perception', 'tactile_estimator', params_file=CONFIG,
                               params={'input_queue_depth': 1000, 'diagnostics_rate_hz': 5.0})
    diagnostics = ros_graph.subscribe(DiagnosticArray, '/diagnostics')
    tact_pub = ros_graph.publisher(TactileArray, '/paip/tactile', 100)
    ros_graph.wait_for_subscribers('/paip/tactile', timeout=20.0)
    frame = itertools.count()
    ros_graph.publish_until(tact_pub, lambda: tactile(1.0 + next(frame) / 120.0, 0.2, None),
                            frames_counted(diagnostics, 'tactile'), what='a skin frame counted')
    primes = next(frame)
    lost = {5, 6, 7, 20, 41, 42, 58}
    for i in range(60):
        if i not in lost:
            tact_pub.publish(tactile(1.0 + (primes + i) / 120.0, 0.2, None))
            time.sleep(1.0 / 120.0)

    def counted(array):
        values = estimator_values(array)
        return values is not None and values['tactile_frames_missed'] == '7' and (
            53 < int(values['tactile_frames']) <= 53 + primes)
    values = estimator_values(diagnostics.wait_for(1, timeout=20.0, predicate=counted)[-1])
    assert values['proximity_frames'] == '0' and values['objects'] == '0'
    warned = [s for a in diagnostics.messages for s in a.status
              if s.name == 'tactile_estimator' and s.message == 'input frames missing']
    assert warned, 'no WARN while frames went missing'


@pytest.mark.parametrize('log_level', ['info', 'debug'])
def test_too_close_readings_are_counted_quietly_and_faulty_ones_warned(ros_graph, log_level):
    """A skin unit pressed on an object reads below min_range: counted, no WARN; -1 m warns.

    At DEBUG the quiet drops are logged, and the warning after them must not fail (rclpy
    refuses a change of severity at one call site).
    """
    node = ros_graph.start_executable('paip_perception', 'tactile_estimator', params_file=CONFIG,
                                      params={'diagnostics_rate_hz': 5.0},
                                      ros_args=['--log-level', f'tactile_estimator:={log_level}'])
    diagnostics = ros_graph.subscribe(DiagnosticArray, '/diagnostics')
    prox_pub = ros_graph.publisher(ProximityArray, '/paip/proximity', 100)
    ros_graph.wait_for_subscribers('/paip/proximity', timeout=20.0)
    xs = np.linspace(0.48, 0.52, 12)
    # frames that see nothing until one is counted: only then is a burst sure to arrive whole
    stamps = iter(0.001 * (i + 1) for i in range(1000))
    ros_graph.publish_until(prox_pub, lambda: proximity(next(stamps), xs, 0.40, 0.30),
                            frames_counted(diagnostics, 'proximity'),
                            what='a proximity frame counted')
    for k in range(5):   # the face 1 mm ahead of every ray, closer than min_range (2 mm)
        prox_pub.publish(proximity(1.0 + 0.01 * k, xs, 0.301, 0.30))

    def counted(array):
        values = estimator_values(array)
        return values is not None and values.get('dropped_proximity:below_min_range') == '60'
    diagnostics.wait_for(1, timeout=20.0, predicate=counted)
    assert 'WARN' not in node.output()
    assert ('proximity: dropped below_min_range' in node.output()) == (log_level == 'debug')

    faulty = proximity(1.1, xs, 0.30, 0.27)
    faulty.ranges = [-1.0] + list(faulty.ranges[1:])
    prox_pub.publish(faulty)
    ros_graph.wait_until(lambda: 'range_out_of_limits x1' in node.output(), timeout=20.0,
                         what='a warning naming the negative range')
    assert node.returncode is None


@pytest.mark.parametrize('params', [{'grid_size': 3}, {'theta_max': [400.0, 400.0]},
                                    {'velocity_source': 'magic'}])
def test_bad_parameters_are_refused_with_status_2(ros_graph, params):
    node = ros_graph.start_executable('paip_perception', 'tactile_estimator', params=params)
    assert node.wait(timeout=30.0) == 2
    assert 'Traceback' not in node.output()
