"""The rclpy Node every PaiP node derives from: no default QoS-event handlers.

Why: rclpy's SingleThreadedExecutor rebuilds its wait set in Python on every wake, and each
QoS-event handler is one more waitable in it. rclpy gives every publisher and subscription two
by default (incompatible QoS, incompatible type), including the node's own /parameter_events
publisher and its /clock subscription, and the loop's nodes wake about 2000 times per second of
sim time. Without them the whole graph used 106 instead of 121 s of CPU for the same 15 s
episode (objects_11 seed 2, 2-core development machine, docs/architecture.md "Where the loop's
CPU goes"), and ran 15 % faster.

The handlers only log a warning. A mismatch with a node outside the project is still reported
by that node's own default handler, on its side; a caller that wants the events here passes
``event_callbacks`` itself.
"""
from __future__ import annotations

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node


class PaipNode(Node):
    """A Node whose publishers and subscriptions add no event handler unless asked to."""

    def create_publisher(self, *args, event_callbacks: PublisherEventCallbacks | None = None,
                         **kwargs):
        """Node.create_publisher; ``event_callbacks`` defaults to none at all."""
        if event_callbacks is None:
            event_callbacks = PublisherEventCallbacks(use_default_callbacks=False)
        return super().create_publisher(*args, event_callbacks=event_callbacks, **kwargs)

    def create_subscription(self, *args,
                            event_callbacks: SubscriptionEventCallbacks | None = None, **kwargs):
        """Node.create_subscription; ``event_callbacks`` defaults to none at all."""
        if event_callbacks is None:
            event_callbacks = SubscriptionEventCallbacks(use_default_callbacks=False)
        return super().create_subscription(*args, event_callbacks=event_callbacks, **kwargs)
