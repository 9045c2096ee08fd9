"""PaipNode: no default QoS-event waitables, messages still flow, asked-for events still come."""
import threading

from rclpy.event_handler import EventHandler, SubscriptionEventCallbacks
from rclpy.node import Node
from std_msgs.msg import String

from paip_bringup.paip_node import PaipNode


def _event_handlers(node: Node) -> int:
    return sum(isinstance(w, EventHandler) for w in node.waitables)


def _with_one_publisher_and_subscription(node: Node) -> Node:
    node.create_publisher(String, '/paip_test/out', 10)
    node.create_subscription(String, '/paip_test/in', lambda msg: None, 10)
    return node


def test_paip_node_adds_no_event_handlers_where_rclpy_adds_two_per_endpoint(ros_graph):
    plain = _with_one_publisher_and_subscription(Node('plain', context=ros_graph.context))
    lean = _with_one_publisher_and_subscription(PaipNode('lean', context=ros_graph.context))
    try:
        # rclpy: incompatible QoS and incompatible type on each, /parameter_events included
        assert _event_handlers(plain) >= 6
        assert _event_handlers(lean) == 0
    finally:
        plain.destroy_node()
        lean.destroy_node()


def test_paip_node_delivers_messages_and_the_events_a_caller_asks_for(ros_graph):
    node = ros_graph.add_node(PaipNode('lean_endpoints', context=ros_graph.context))
    matched = threading.Event()
    received = []
    node.create_subscription(
        String, '/paip_test/chatter', received.append, 10,
        event_callbacks=SubscriptionEventCallbacks(matched=lambda info: matched.set(),
                                                   use_default_callbacks=False))
    assert _event_handlers(node) == 1   # the caller's callbacks, as given
    publisher = node.create_publisher(String, '/paip_test/chatter', 10)
    ros_graph.wait_until(matched.is_set, timeout=10.0, what='the matched event')

    def published_and_received() -> bool:
        publisher.publish(String(data='hello'))
        return any(msg.data == 'hello' for msg in received)

    ros_graph.wait_until(published_and_received, timeout=10.0, what='a message through PaipNode')
