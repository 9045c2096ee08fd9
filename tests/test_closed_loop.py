"""The closed loop end to end: every node of the graph, one short seeded episode.

The graph runs composed in one process on one executor (paip graph --composed), in this test's
own ROS domain; the test watches the simulator's episode status over DDS as well as the run's
summary file. Lockstep keeps the episode deterministic and independent of machine load.
"""
import json

from paip_bringup.episode import (ControllerActivity, controller_samples, lockstep_counts,
                                  perception_counts)
from paip_bringup.recording import read_bag
from paip_msgs.msg import EpisodeStatus, PlannerStats
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

pytestmark = pytest.mark.integration
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_a_short_episode_reaches_its_target_without_catastrophe(ros_graph, tmp_path):
    out = tmp_path / 'episode'
    episodes = ros_graph.subscribe(EpisodeStatus, '/paip/sim/episode', LATCHED)
    stats = ros_graph.subscribe(PlannerStats, '/paip/planner/stats')
    run = ros_graph.start_executable(
        'paip_bringup', 'run_graph',
        args=['--composed', '--mode', 'lockstep', '--object-count', '2', '--seed', '1',
              '--budget', '60', '--record', '--out', str(out)])
    reached = episodes.wait_for(timeout=900.0, predicate=lambda m: m.success or m.catastrophic)
    assert run.wait(timeout=120.0) == 0, run.output()[-3000:]
    final = reached[-1]
    assert final.success and not final.catastrophic, list(final.events)
    assert all(final.targets_reached)
    summary = json.loads((out / 'episode.json').read_text())
    assert summary['success'] and not summary['catastrophic']
    assert summary['outcome'] == 'success'
    assert summary['distance_to_target_m'] == 0.0   # the bridge's: every target reached
    assert summary['max_contact_force_n'] < 80.0
    assert len(stats.messages) > 50, 'the planner must have replanned throughout'
    assert any(m.exact for m in stats.messages)
    assert (out / 'bag' / 'metadata.yaml').exists()
    assert_controller_activity_matches_the_bag(summary, out / 'bag')
    assert_skin_frames_match_the_bag(summary, out / 'bag')
    assert_lockstep_counts_match_the_bag(summary, out / 'bag')


def assert_lockstep_counts_match_the_bag(summary: dict, bag) -> None:
    """The bridge reported its lockstep counts, and the summary holds the episode's last.

    The supervisor records each message before it reads it, and both stop at the episode's
    end, so the bag's last bridge report is the one the summary was made from. (Whether a
    time-out happened depends on this machine's load; that the count arrives does not.)
    """
    counts = [c for _, _, array in read_bag(bag, {'/diagnostics'})
              for c in lockstep_counts(array)]
    assert counts, 'the bridge published no diagnostics'
    assert (summary['lockstep_timeouts'], summary['lockstep_resyncs']) == counts[-1]


def assert_skin_frames_match_the_bag(summary: dict, bag) -> None:
    """Perception got the skin frames, and the summary's counts are its own /diagnostics.

    The bridge sends 120 skin frames per sim second; the summary counts from perception's
    first report inside the episode, so it lies within a report or two of the sim time's
    worth, and it can hold no more missed frames than perception reported in all.
    """
    counts = [c for _, _, array in read_bag(bag, {'/diagnostics'})
              for c in perception_counts(array)]
    assert counts, 'perception published no diagnostics'
    sent = summary['tactile_frames'] + summary['tactile_frames_missed']
    assert 120.0 * (summary['sim_time_s'] - 2.5) <= sent <= 120.0 * summary['sim_time_s'] + 1
    assert summary['tactile_frames_missed'] <= counts[-1][1]


def assert_controller_activity_matches_the_bag(summary: dict, bag) -> None:
    """The summary's guard and back-off times are the controller's own /diagnostics.

    The bag also holds the diagnostics from before the episode started, and it is closed when
    the episode ends; replayed over the episode's last sim_time_s, they must give the summary's
    times within a diagnostics period or two (where the window's edges fall).
    """
    samples = [sample for _, _, array in read_bag(bag, {'/diagnostics'})
               for sample in controller_samples(array)]
    assert samples, 'the controller published no diagnostics'
    start_s = samples[-1][0] - summary['sim_time_s']
    replayed = ControllerActivity()
    for sample in samples:
        if sample[0] >= start_s:
            replayed.add(*sample)
    assert summary['backoff_s'] == pytest.approx(replayed.backoff_s, abs=0.25)
    assert summary['body_guard_s'] == pytest.approx(replayed.body_guard_s, abs=0.25)
    assert summary['body_yield_s'] == pytest.approx(replayed.body_yield_s, abs=0.25)
