"""The installed `episode_supervisor` on a real DDS graph: what it subscribes to.

Without a bag it needs the episode status, the pool, the planner's stats and /diagnostics;
subscribing to the 240 Hz arm state and the 120 Hz skin as well cost it 40 % of a core in
rclpy's executor, taken from the loop it supervises. With a bag it records them all, and the
e-skin's rays only when asked (record_proximity).
"""
import pytest

from paip_bringup.episode_supervisor_node import (PROXIMITY_TOPIC, RECORDED_TOPICS,
                                                  SUMMARY_TOPICS)

pytestmark = pytest.mark.integration
HIGH_RATE_TOPICS = ('/joint_states', '/paip/ee_odom', '/paip/tactile')
SUPERVISOR_NODE = 'episode_supervisor'


def start_supervisor(graph, **params):
    """The supervisor alone: no graph to supervise, so it waits (and exits after a minute)."""
    return graph.start_executable('paip_bringup', 'episode_supervisor',
                                  params={'ready_timeout_s': 60.0, **params})


def supervisor_subscribes(graph, topic: str) -> bool:
    """Whether the supervisor's own node has a subscription to ``topic`` in the graph.

    Counting every subscriber once failed in CI (2026-12-21) on an endpoint from outside this
    test; the node name says whose a subscription is.
    """
    return any(info.node_name == SUPERVISOR_NODE
               for info in graph.node.get_subscriptions_info_by_topic(topic))


def test_without_a_bag_only_what_the_summary_reads_is_subscribed(ros_graph):
    node = start_supervisor(ros_graph)
    for topic in SUMMARY_TOPICS:
        ros_graph.wait_until(lambda t=topic: supervisor_subscribes(ros_graph, t), 30.0,
                             f'the supervisor subscribed to {topic}')
    for topic in HIGH_RATE_TOPICS:
        assert not supervisor_subscribes(ros_graph, topic), topic
    assert node.returncode is None


@pytest.mark.parametrize('record_proximity', [False, True])
def test_with_a_bag_every_recorded_topic_is_subscribed(ros_graph, tmp_path, record_proximity):
    node = start_supervisor(ros_graph, bag_path=str(tmp_path / 'bag'),
                            record_proximity=record_proximity)
    expected = RECORDED_TOPICS + ((PROXIMITY_TOPIC,) if record_proximity else ())
    for topic, _, _ in expected:
        ros_graph.wait_until(lambda t=topic: supervisor_subscribes(ros_graph, t), 30.0,
                             f'the supervisor subscribed to {topic}')
    if not record_proximity:
        assert not supervisor_subscribes(ros_graph, PROXIMITY_TOPIC[0])
    assert node.returncode is None
