"""Episode bookkeeping, rosbag2 recording through rosbags, and pictures drawn from a bag."""
from geometry_msgs.msg import Point, Point32, PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
import numpy as np
from PIL import Image
import pytest
from rclpy.serialization import serialize_message

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from paip_bringup.episode import (ControllerActivity, EpisodeSummary, ObjectReport,
                                  SkinFrameCount, TargetSequencer, controller_samples,
                                  lockstep_counts, perception_counts)
from paip_bringup.graph import BASELINE_PLANNER, PAIP_PLANNER, graph_nodes
from paip_bringup.picture import load_trace, save_animation, save_picture
from paip_bringup.recording import BagRecorder, read_bag
from paip_bringup.ros_messages import occupancy_grid_msg
from paip_bringup.episode_supervisor_node import RECORDED_TOPICS
from paip_msgs.msg import EpisodeStatus, InteractionObject, ObjectArray


def test_targets_are_handed_out_in_order_skipping_reached_and_abandoned():
    sequencer = TargetSequencer([(0.4, 0.3), (0.5, 0.4), (0.6, 0.5)])
    assert sequencer.next_index() == 0
    sequencer.update_reached([True, False, False])
    assert sequencer.next_index() == 1
    sequencer.abandon(1)
    assert sequencer.next_index() == 2
    sequencer.update_reached([False, False, True])  # reached stays reached
    assert sequencer.reached == [True, False, True]
    assert sequencer.next_index() is None
    sequencer.update_reached([True])  # wrong length: ignored
    assert sequencer.reached == [True, False, True]


def test_summary_describes_touched_and_inoperable_objects():
    summary = EpisodeSummary(success=True, outcome='success', targets_reached=[True],
                             sim_time_s=12.0, replan_hz=50.0, replans=600, objects=[
                                 ObjectReport(1, 'modelled', [80.0, 2.0, 1.5], True, 0.12, 40),
                                 ObjectReport(2, 'modelled', [400.0, 0.0, 0.0], False, 1.0, 9),
                                 ObjectReport(3, 'unmodelled', [0.0, 0.0, 0.0], True, 0.0, 0)])
    text = summary.describe()
    assert 'targets reached: 1/1' in text
    assert 'touched: 2, found inoperable (avoided): 1' in text
    assert 'object 2: modelled' in text and 'INOPERABLE' in text
    assert 'object 3' not in text


def test_controller_activity_counts_sim_time_in_each_behaviour():
    activity = ControllerActivity()
    activity.add(10.0, 'TRACK', 0.0)         # the first sample only starts the clock
    activity.add(10.1, 'TRACK', 3.5)         # guard active for the 0.1 s up to this sample
    activity.add(10.3, 'BACKOFF', 7.0)       # both, 0.2 s
    activity.add(10.3, 'BACKOFF', 9.0)       # same stamp: no time, but the peak counts
    activity.add(10.2, 'BACKOFF', 0.0)       # stamp went back: nothing
    activity.add(10.4, 'HOLD', 0.0)
    activity.add(10.6, 'HOLD', 8.0, True)    # the task yields to the guard: 0.2 s of each
    assert activity.body_guard_s == pytest.approx(0.5)
    assert activity.body_yield_s == pytest.approx(0.2)
    assert activity.body_guard_max_force_n == 9.0
    assert activity.backoff_s == pytest.approx(0.2)


def test_controller_samples_read_only_the_controller_and_survive_bad_text():
    array = DiagnosticArray(status=[
        DiagnosticStatus(name='impedance_controller', message='HOLD',
                         values=[KeyValue(key='body_guard_force_n', value='4.5'),
                                 KeyValue(key='body_yield', value='True')]),
        DiagnosticStatus(name='sim_bridge', message='OK',
                         values=[KeyValue(key='body_guard_force_n', value='99')]),
        DiagnosticStatus(name='impedance_controller', message='TRACK',
                         values=[KeyValue(key='body_guard_force_n', value='n/a')])])
    array.header.stamp.sec, array.header.stamp.nanosec = 12, 500_000_000
    assert controller_samples(array) == [(12.5, 'HOLD', 4.5, True),
                                         (12.5, 'TRACK', 0.0, False)]


def test_skin_frame_count_starts_at_the_first_report_of_the_episode():
    count = SkinFrameCount()
    count.add(1200, 4)        # start-up: the zero
    count.add(1320, 4)
    count.add(1440, 10)
    assert (count.frames, count.missed) == (240, 6)
    count.add(50, 1)          # perception restarted: a new zero
    count.add(170, 1)
    assert (count.frames, count.missed) == (120, 0)


@pytest.mark.parametrize('read, name, keys, expected', [
    (perception_counts, 'tactile_estimator', ('tactile_frames', 'tactile_frames_missed'),
     [(900, 12)]),
    (lockstep_counts, 'sim_bridge', ('lockstep_timeouts', 'lockstep_resyncs'), [(900, 12)]),
])
def test_diagnostic_counts_read_only_their_node_and_skip_bad_text(read, name, keys, expected):
    def status(node, first, second):
        return DiagnosticStatus(name=node, values=[KeyValue(key=keys[0], value=first),
                                                   KeyValue(key=keys[1], value=second)])
    array = DiagnosticArray(status=[status(name, '900', '12'),
                                    status('impedance_controller', '5', '5'),
                                    status(name, 'many', '1'),
                                    DiagnosticStatus(name=name)])
    assert read(array) == expected


def test_summary_says_what_the_controller_did():
    text = EpisodeSummary(body_guard_s=1.25, body_guard_max_force_n=6.0, body_yield_s=0.4,
                          backoff_s=0.5, targets_reached=[False]).describe()
    assert 'body guard active 1.2 s (largest repulsion 6.0 N)' in text
    assert 'the task yielding to it 0.4 s' in text
    assert 'backing off a contact 0.5 s' in text
    text = EpisodeSummary(tactile_frames=950, tactile_frames_missed=50).describe()
    assert 'perception: 950 skin frames, 50 missed (5.0 %)' in text
    text = EpisodeSummary(lockstep_timeouts=2, lockstep_resyncs=1).describe()
    assert 'lockstep: 2 time-outs, 1 expired waits after a late answer' in text
    short = EpisodeSummary(outcome='timeout', targets_reached=[True, False],
                           distance_to_target_m=0.0056).describe()
    assert 'targets reached: 1/2, ended 5.6 mm from the next' in short
    assert 'mm from the next' not in EpisodeSummary(targets_reached=[True],
                                                    distance_to_target_m=0.0).describe()


def test_the_loop_swaps_only_the_planner():
    paip = graph_nodes('paip')
    model = graph_nodes('model')
    assert len(paip) == len(model) == 6
    assert PAIP_PLANNER in paip and BASELINE_PLANNER in model and PAIP_PLANNER not in model
    with pytest.raises(ValueError, match='planner must be one of'):
        graph_nodes('magic')


def synthetic_episode_bag(path):
    topics = {topic: type_name for topic, type_name, _ in RECORDED_TOPICS}
    recorder = BagRecorder(path, topics, storage='sqlite3')
    grid = OccupancyGrid()
    grid.header.frame_id = 'world'
    grid.info.width = grid.info.height = 20
    grid.info.resolution = 0.0275
    grid.info.origin.position.x, grid.info.origin.position.y = 0.30, 0.05
    cells = np.zeros((20, 20), dtype=np.int8)
    cells[8:12, 5:9] = 100
    cells[8:12, 12:15] = 30
    grid.data = cells.ravel().tobytes()
    recorder.write('/paip/cost_map', 0, serialize_message(grid))
    reach = np.zeros((20, 20), dtype=np.int8)
    reach[:, :3] = 100                      # the arm cannot reach the left wall's band
    recorder.write('/paip/planner/arm_reach', 0,
                   serialize_message(occupancy_grid_msg(reach, (0.30, 0.05), 0.0275)))
    pool = ObjectArray()
    obj = InteractionObject(id=4, operable=False, sample_count=12, operational_cost=1.0)
    obj.centroid = Point(x=0.49, y=0.33)
    obj.footprint.points = [Point32(x=0.44, y=0.27), Point32(x=0.55, y=0.27),
                            Point32(x=0.55, y=0.38)]
    pool.objects.append(obj)
    recorder.write('/paip/objects', 1, serialize_message(pool))
    recorder.write('/paip/sim/ground_truth', 1, serialize_message(pool))
    status = EpisodeStatus(targets=[Point(x=0.7, y=0.5)], targets_reached=[False])
    recorder.write('/paip/sim/episode', 1, serialize_message(status))
    for i in range(30):
        odom = Odometry()
        odom.pose.pose.position.x = 0.35 + 0.01 * i
        odom.pose.pose.position.y = 0.10 + 0.013 * i
        recorder.write('/paip/ee_odom', int(i * 0.1e9), serialize_message(odom))
    plan = Path(poses=[PoseStamped()])
    recorder.write('/paip/plan', 2, serialize_message(plan))
    recorder.close()
    return recorder.count


def test_bag_round_trip_keeps_every_message_in_order(tmp_path):
    written = synthetic_episode_bag(tmp_path / 'bag')
    messages = list(read_bag(tmp_path / 'bag'))
    assert len(messages) == written == 36
    stamps = [stamp for _, stamp, _ in messages]
    assert stamps == sorted(stamps)
    grids = [m for topic, _, m in messages if topic == '/paip/cost_map']
    assert np.frombuffer(bytes(grids[0].data), dtype=np.int8).reshape(20, 20)[9, 6] == 100


def test_picture_and_animation_are_drawn_from_the_bag(tmp_path):
    synthetic_episode_bag(tmp_path / 'bag')
    trace = load_trace(tmp_path / 'bag')
    assert len(trace.ee_xy) == 30 and trace.episode.targets[0].x == pytest.approx(0.7)
    assert np.asarray(trace.arm_reach.data, dtype=np.int8).reshape(20, 20)[5, 1] == 100
    save_picture(trace, tmp_path / 'episode.png')
    trace_without = load_trace(tmp_path / 'bag')
    trace_without.arm_reach = None
    save_picture(trace_without, tmp_path / 'without_reach.png')
    with Image.open(tmp_path / 'episode.png') as a, \
            Image.open(tmp_path / 'without_reach.png') as b:
        assert a.size == b.size and np.any(np.asarray(a) != np.asarray(b)), 'layer not drawn'
    frames = save_animation(trace, tmp_path / 'episode.gif', frame_period_s=0.5)
    assert frames == 7  # every 0.5 s from 0 to 2.5 s, then the final state at 2.9 s
    with Image.open(tmp_path / 'episode.png') as png:
        assert png.size[0] > 300 and png.size[1] > 300
    with Image.open(tmp_path / 'episode.gif') as gif:
        assert gif.n_frames == frames
