"""A minimal node for the harness's own tests: publishes paip_msgs/MotionIntent at a set rate.

Kept under tests/ (not installed): it proves that a node started as its own process reaches the
test over DDS, that it stops cleanly on SIGINT and SIGTERM, and that a bad parameter is refused.
"""
import sys

from paip_bringup.node_main import run_node
from paip_bringup.params import ParamSpec, declare_parameters
from paip_msgs.msg import MotionIntent
from rclpy.node import Node

PARAMETERS = (
    ParamSpec('rate_hz', 20.0, 'Publication rate, Hz.', min=0.1, max=1000.0),
    ParamSpec('reason', 'harness', 'Text put in every message.'),
)


class IntentTalker(Node):
    """Publishes a MotionIntent whose object_id counts the messages sent."""

    def __init__(self) -> None:
        super().__init__('intent_talker')
        self.params = declare_parameters(self, PARAMETERS)
        self.publisher = self.create_publisher(MotionIntent, '/paip/motion_intent', 10)
        self.count = 0
        self.create_timer(1.0 / self.params.rate_hz, self.publish)

    def publish(self) -> None:
        """Send the next message."""
        msg = MotionIntent(mode=MotionIntent.PERCEPTION, object_id=self.count,
                           reason=self.params.reason)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = 'world'
        msg.target.x = 0.5
        self.publisher.publish(msg)
        self.count += 1


if __name__ == '__main__':
    sys.exit(run_node(IntentTalker))
