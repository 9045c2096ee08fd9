"""Small helpers for this package's ROS tests."""
import time


def publish_until(ros_graph, pub, msg, done, timeout=30.0, what='an answer'):
    """Publish msg again every 0.2 s until done() holds.

    A message sent before the publisher has matched the subscriber is lost; the tests send
    only messages whose repetition is harmless (the same plan, a state the node refuses).
    """
    deadline = time.monotonic() + timeout
    while True:
        pub.publish(msg)
        try:
            ros_graph.wait_until(done, 0.2, what)
            return
        except TimeoutError:
            if time.monotonic() > deadline:
                raise
