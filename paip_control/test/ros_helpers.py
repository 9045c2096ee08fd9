"""Small helpers for this package's ROS tests."""
import time


def publish_until(ros_graph, pub, msg, done, timeout=30.0, what='an answer'):
    """Publish msg (or msg(), when it is callable: a new message each time) every 0.2 s until
    done() holds.

    A message sent before the publisher has matched the subscriber is lost, and so is an
    answer sent before the node's publisher has matched the test's subscriber: either way
    the exchange has to be repeated. Repeat only what is harmless to repeat (the same plan),
    or pass a callable that makes a fresh message each time (a joint state with a later
    stamp: the same stamp again is refused, and would never be answered).
    """
    deadline = time.monotonic() + timeout
    while True:
        pub.publish(msg() if callable(msg) else msg)
        try:
            ros_graph.wait_until(done, 0.2, what)
            return
        except TimeoutError:
            if time.monotonic() > deadline:
                raise
