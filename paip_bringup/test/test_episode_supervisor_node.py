"""The installed `episode_supervisor` on a real DDS graph: what it subscribes to.

Without a bag it needs the episode status, the pool, the planner's stats and /diagnostics;
subscribing to the 240 Hz arm state and the 120 Hz skin as well cost it 40 % of a core in
rclpy's executor, taken from the loop it supervises. With a bag it records them all.
"""
import pytest

from paip_bringup.episode_supervisor_node import RECORDED_TOPICS, SUMMARY_TOPICS

pytestmark = pytest.mark.integration
HIGH_RATE_TOPICS = ('/joint_states', '/paip/ee_odom', '/paip/tactile')


def start_supervisor(graph, **params):
    """The supervisor alone: no graph to supervise, so it waits (and exits after a minute)."""
    return graph.start_executable('paip_bringup', 'episode_supervisor',
                                  params={'ready_timeout_s': 60.0, **params})


def test_without_a_bag_only_what_the_summary_reads_is_subscribed(ros_graph):
    node = start_supervisor(ros_graph)
    for topic in SUMMARY_TOPICS:
        ros_graph.wait_for_subscribers(topic, timeout=30.0)
    for topic in HIGH_RATE_TOPICS:
        assert ros_graph.node.count_subscribers(topic) == 0, topic
    assert node.returncode is None


def test_with_a_bag_every_recorded_topic_is_subscribed(ros_graph, tmp_path):
    node = start_supervisor(ros_graph, bag_path=str(tmp_path / 'bag'))
    for topic, _, _ in RECORDED_TOPICS:
        ros_graph.wait_for_subscribers(topic, timeout=30.0)
    assert node.returncode is None
