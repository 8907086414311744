"""The target node: one target's policy over ROS 2 topics (a thin adapter over bob_target.core).

Each step the world tells the target its pose, the agents in contact with it and the other targets'
positions (all stamped with the step); the target answers with its velocity on cmd_vel. Rejected
inputs are counted per reason and published (JSON) on `rejected`, as an agent does.

    bob-target --ros-args -r __ns:=/target_0 -p target_id:=0 -p seed:=7 -p arena:=30.0
"""

import sys

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.node import Node

from bob_interfaces import topics
from bob_interfaces.params import params_of
from bob_interfaces.ros import messages, qos, spinning
from bob_interfaces.ros.counts import CountsTopic
from bob_interfaces.ros.parameters import declare
from bob_target.core import Command, TargetCore, TargetSetup
from bob_target.params import TargetParams

PARAMETERS = {**params_of(TargetSetup), **params_of(TargetParams)}
HELLO_PERIOD_S = 0.2


class TargetNode(Node):
    def __init__(self) -> None:
        super().__init__("target")
        value = declare(self, PARAMETERS)
        self.core = TargetCore(
            TargetParams(**{name: value[name] for name in params_of(TargetParams)}),
            TargetSetup(**{name: value[name] for name in params_of(TargetSetup)}),
        )
        profile = qos.STEP_QOS
        self.cmd_pub = self.create_publisher(TwistStamped, topics.TARGET_CMD_VEL, profile)
        self.counts = CountsTopic(self, self.core.rejected)
        self.probes = messages.Probes((topics.TARGET_POSE, topics.TARGET_CONTACTS, topics.TARGET_OTHERS))
        self.create_subscription(PoseStamped, topics.TARGET_POSE, lambda m: self.take(topics.TARGET_POSE, m), profile)
        for part in ("contacts", "others"):
            topic = topics.TARGET_CONTACTS if part == "contacts" else topics.TARGET_OTHERS
            self.create_subscription(PoseArray, topic, lambda m, p=part, t=topic: self.take(t, m, p), profile)
        self.hello_timer = self.create_timer(HELLO_PERIOD_S, self.say_hello)

    def take(self, topic: str, msg: PoseStamped | PoseArray, part: str = "") -> None:
        """An input to the core, unless it is the world's start-up probe (noted for the hello)."""
        if self.probes.take(topic, msg):
            return
        ns, frame = messages.ns_of(msg.header.stamp), msg.header.frame_id
        if part:
            self.send(self.core.on_points(part, ns, frame, messages.pose_points(msg)))
        else:
            self.send(self.core.on_pose(ns, frame, msg.pose.position.x, msg.pose.position.y))

    def say_hello(self) -> None:
        """Readiness: a zero command stamped step 0 once the world's probe has arrived on every input (the
        round trip that proves this node hears and is heard), until the first step arrives."""
        if self.core.done_step:
            self.hello_timer.cancel()
        elif self.probes.complete:
            self.cmd_pub.publish(messages.twist_stamped(0.0, 0.0, messages.step_stamp(self.core.clock, 0)))

    def send(self, commands: list[Command]) -> None:
        for command in commands:
            stamp = messages.step_stamp(self.core.clock, command.step)
            self.cmd_pub.publish(messages.twist_stamped(command.vx, command.vy, stamp))


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-target", lambda: [TargetNode()], args)


if __name__ == "__main__":
    sys.exit(main())
