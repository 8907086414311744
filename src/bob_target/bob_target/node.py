"""The target node: one target's policy over ROS 2 topics (a thin adapter over bob_target.policy).

Each step the world tells the target its pose, the agents in contact with it and the other targets'
positions (all stamped with the step); the target answers with its velocity on cmd_vel.

    bob-target --ros-args -r __ns:=/target_0 -p target_id:=0 -p seed:=7 -p arena:=30.0
"""

import sys
from dataclasses import replace

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from bob_interfaces import messages, spinning, topics
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_interfaces.ros_params import declare, floating, integer
from bob_target import policy
from bob_target.params import TargetParams

INPUTS = ("pose", "contacts", "others")
NODE_PARAMETERS = {
    "target_id": integer(0, "this target's index", 0, 1_000_000),
    "seed": integer(0, "run seed of this target's random stream", 0, 2**63 - 1),
    "arena": floating(30.0, "arena side length L (model units)", 1e-9),
    "seconds_per_step": floating(1.0, "seconds of ROS time per model step", 1e-9),
}


class TargetNode(Node):
    def __init__(self) -> None:
        super().__init__("target")
        defaults = TargetParams()
        policy_specs = {
            name: (getattr(defaults, name), ParameterDescriptor(description=f"target policy parameter {name}"))
            for name in TargetParams.__dataclass_fields__
        }
        value = declare(self, {**NODE_PARAMETERS, **policy_specs})
        self.params = TargetParams(**{name: value[name] for name in TargetParams.__dataclass_fields__})
        self.arena = value["arena"]
        key, stream = run_key(value["seed"]), stream_id(StreamKind.TARGET, value["target_id"])
        self.draw_at = lambda step: lambda draw: uniform(key, stream, step, draw)
        self.step_clock = messages.StepClock(value["seconds_per_step"])
        self.state: policy.TargetState | None = None
        self.done_step = 0
        self.pending: dict[int, dict[str, object]] = {}
        self.rejected: dict[str, int] = {}
        qos = topics.STEP_QOS
        self.cmd_pub = self.create_publisher(TwistStamped, topics.TARGET_CMD_VEL, qos)
        self.create_subscription(PoseStamped, topics.TARGET_POSE, self.on_pose, qos)
        self.create_subscription(PoseArray, topics.TARGET_CONTACTS, lambda m: self.on_points("contacts", m), qos)
        self.create_subscription(PoseArray, topics.TARGET_OTHERS, lambda m: self.on_points("others", m), qos)
        self.hello_timer = self.create_timer(0.2, self.say_hello)

    def say_hello(self) -> None:
        """Readiness: a zero command stamped step 0, until the first step arrives."""
        if self.done_step:
            self.hello_timer.cancel()
        elif self.cmd_pub.get_subscription_count() > 0:
            self.cmd_pub.publish(messages.twist_stamped(0.0, 0.0, self.step_clock.stamp(0)))

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def on_pose(self, msg: PoseStamped) -> None:
        try:
            step, x, y = messages.read_pose(msg, self.step_clock)
        except messages.MessageError as error:
            return self.reject("pose_" + error.reason)
        self.store(step, "pose", (x, y))

    def on_points(self, name: str, msg: PoseArray) -> None:
        try:
            step, points = messages.read_pose_array(msg, self.step_clock)
        except messages.MessageError as error:
            return self.reject(f"{name}_{error.reason}")
        self.store(step, name, points)

    def store(self, step: int, name: str, value: object) -> None:
        if step <= self.done_step:
            return self.reject("stale_step")
        got = self.pending.setdefault(step, {})
        got[name] = value
        if all(k in got for k in INPUTS):
            self.act(step, got)

    def act(self, step: int, got: dict) -> None:
        x, y = got["pose"]
        if self.state is None:
            self.state = policy.initial_state(x, y, self.arena, self.draw_at(0))
        else:
            self.state = replace(self.state, x=x, y=y)
        contacts, others = got["contacts"], got["others"]
        self.state = policy.step(self.state, contacts, others, self.params, self.arena, self.draw_at(step))
        self.done_step = step
        self.pending = {s: v for s, v in self.pending.items() if s > step}
        self.cmd_pub.publish(messages.twist_stamped(self.state.vx, self.state.vy, self.step_clock.stamp(step)))


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-target", lambda: [TargetNode()], args)


if __name__ == "__main__":
    sys.exit(main())
