"""A node's rejection counts on its `rejected` topic: JSON {reason: count}, latched, published when they
changed and at most once per period (steady clock, so a flood of bad input cannot flood the topic)."""

import json

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import String

from bob_interfaces import topics
from bob_interfaces.assembly import Rejections
from bob_interfaces.ros import qos

PERIOD_S = 0.5


class CountsTopic:
    def __init__(self, node: Node, counts: Rejections, period: float = PERIOD_S) -> None:
        self.node, self.counts, self.published = node, counts, {}
        self.publisher = node.create_publisher(String, topics.REJECTED, qos.LATCHED_QOS)
        self.timer = node.create_timer(period, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self) -> None:
        if self.counts != self.published:
            self.published = dict(self.counts)
            self.publisher.publish(String(data=json.dumps(self.published, sort_keys=True)))

    def destroy(self) -> None:
        self.node.destroy_timer(self.timer)
        self.node.destroy_publisher(self.publisher)
