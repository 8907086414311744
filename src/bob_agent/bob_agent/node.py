"""The agent node: one buoy's strategy over ROS 2 topics (a thin adapter over bob_agent.strategy).

Inputs are only what a buoy has: its pose, its detections and the beacons its radio received (the
inbox). Each step it perceives (pose + detections of the step) and broadcasts its beacon, then on its
inbox picks its k nearest, decides, and commands a velocity. Time is ROS time only (sim time in
simulation): the step of a message is its stamp divided by seconds_per_step.

    bob-agent --ros-args -r __ns:=/bob_3 -p k:=14 -p seed:=7
"""

import re
import sys
from dataclasses import replace

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, UInt8

from bob_agent import strategy
from bob_agent.params import SPEED_RULES, AgentParams
from bob_interfaces import messages, spinning, topics
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_interfaces.ros_params import BIG, declare, floating, integer, text
from bob_interfaces.validation import ParameterError

DEFAULTS = AgentParams()
PARAMETERS = {
    "buoy_id": integer(-1, "this buoy's index in the fleet (-1: from the namespace /bob_<i>)", -1, 1_000_000),
    "seed": integer(0, "run seed of this buoy's random stream", 0, 2**63 - 1),
    "k": integer(DEFAULTS.k, "topological neighbours used for sharing and repulsion", 1, 1_000_000),
    "t_mem": integer(DEFAULTS.t_mem, "memory length in steps", 0, 1_000_000),
    "v_max": floating(DEFAULTS.v_max, "maximum speed, model units per step", 1e-9, BIG),
    "omega": floating(DEFAULTS.omega, "inertia weight", -BIG, BIG),
    "c": floating(DEFAULTS.c, "attraction gain", 0.0, BIG),
    "r_min": floating(DEFAULTS.r_min, "smallest repulsion radius", 1e-9, BIG),
    "r_max": floating(DEFAULTS.r_max, "largest repulsion radius", 1e-9, BIG),
    "dr_search": floating(DEFAULTS.dr_search, "radius growth per step while searching", 0.0, BIG),
    "dr_track": floating(DEFAULTS.dr_track, "radius shrink per step while tracking", 0.0, BIG),
    "exponent": floating(DEFAULTS.exponent, "repulsion exponent d", 1e-9, 64.0),
    "eps": floating(DEFAULTS.eps, "distance floor of the repulsion", 1e-300, 1.0),
    "speed_rule": text(DEFAULTS.speed_rule, "one of " + ", ".join(SPEED_RULES)),
    "metres_per_unit": floating(1.0, "metres per model distance unit (hardware scale)", 1e-9, BIG),
    "seconds_per_step": floating(1.0, "seconds of ROS time per model step", 1e-9, BIG),
    "rate": floating(0.0, "step on a timer at this rate in Hz (0: step on each pose+detections)", 0.0, 1000.0),
}
STRATEGY_FIELDS = [f for f in AgentParams.__dataclass_fields__ if f in PARAMETERS]


class AgentNode(Node):
    """One buoy's agent; publishes beacon, cmd_vel (m/s) and mode in its namespace."""

    def __init__(self, namespace: str | None = None) -> None:
        super().__init__("agent", namespace=namespace or "")
        value = declare(self, PARAMETERS)
        self.params = AgentParams(**{name: value[name] for name in STRATEGY_FIELDS})
        self.buoy_id = value["buoy_id"] if value["buoy_id"] >= 0 else self._id_from_namespace()
        self.key = run_key(value["seed"])
        self.stream = stream_id(StreamKind.AGENT, self.buoy_id)
        self.scale = value["metres_per_unit"]
        self.step_clock = messages.StepClock(value["seconds_per_step"])
        self.speed_scale = self.scale / value["seconds_per_step"]

        self.state: strategy.AgentState | None = None
        self.perceived: int | None = None  # the step of the last perception
        self.decided: int | None = None  # the step of the last decision
        self.pending: dict[int, dict[str, object]] = {}  # step -> pose / detections not yet used
        self.latest_pose: tuple[int, float, float] | None = None
        self.inbox: list[messages.BeaconRow] = []
        self.mode: int | None = None
        self.rejected: dict[str, int] = {}

        qos = topics.STEP_QOS
        self.beacon_pub = self.create_publisher(Float64MultiArray, topics.BEACON, qos)
        self.cmd_pub = self.create_publisher(TwistStamped, topics.CMD_VEL, qos)
        self.mode_pub = self.create_publisher(UInt8, topics.MODE, topics.LATCHED_QOS)
        self.create_subscription(PoseStamped, topics.POSE, self.on_pose, qos)
        self.create_subscription(PoseArray, topics.DETECTIONS, self.on_detections, qos)
        self.create_subscription(Float64MultiArray, topics.INBOX, self.on_inbox, qos)
        self.hello_timer = self.create_timer(0.2, self.say_hello)
        self.timed = value["rate"] > 0
        if self.timed:
            self.create_timer(1.0 / value["rate"], self.on_tick)

    def _id_from_namespace(self) -> int:
        match = re.fullmatch(r"/bob_(\d+)", self.get_namespace())
        if not match:
            raise ParameterError("buoy_id", -1, "an index >= 0, or a node namespace /bob_<i> to take it from")
        return int(match.group(1))

    # ---- readiness: announce step 0 until the first step arrives ----

    def say_hello(self) -> None:
        if self.perceived is not None:
            self.hello_timer.cancel()
            return
        matched = self.beacon_pub.get_subscription_count() > 0 and self.cmd_pub.get_subscription_count() > 0
        if matched:
            hello = messages.BeaconRow(self.buoy_id, 0, 0.0, 0.0, None, False)
            self.beacon_pub.publish(messages.beacon_rows_message([messages.beacon_values(hello)]))

    # ---- inputs ----

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def on_pose(self, msg: PoseStamped) -> None:
        try:
            step, x, y = messages.read_pose(msg, self.step_clock, self.scale)
        except messages.MessageError as error:
            return self.reject("pose_" + error.reason)
        self.latest_pose = (step, x, y)
        if not self.timed:
            self.pending.setdefault(step, {})["pose"] = (x, y)
            self.try_perceive(step)

    def on_detections(self, msg: PoseArray) -> None:
        try:
            step, points = messages.read_pose_array(msg, self.step_clock, self.scale)
        except messages.MessageError as error:
            return self.reject("detections_" + error.reason)
        self.pending.setdefault(step, {})["detections"] = points
        if not self.timed:
            self.try_perceive(step)

    def on_inbox(self, msg: Float64MultiArray) -> None:
        try:
            rows = messages.read_beacon_rows(msg)
        except messages.MessageError as error:
            return self.reject("inbox_" + error.reason)
        self.inbox = rows
        if not self.timed:
            self.try_decide()

    def on_tick(self) -> None:
        """Timer-driven stepping (rate > 0): perceive the latest pose and this step's detections, decide."""
        if self.latest_pose is None:
            return
        step = self.step_clock.step_at(self.get_clock().now().nanoseconds)
        if self.perceived is not None and step <= self.perceived:
            return
        _, x, y = self.latest_pose
        detections = self.pending.get(step, {}).get("detections", [])
        self.perceive(step, x, y, detections)
        self.try_decide()

    # ---- the step ----

    def try_perceive(self, step: int) -> None:
        got = self.pending.get(step, {})
        if "pose" not in got or "detections" not in got:
            return
        if self.perceived is not None and step <= self.perceived:
            self.reject("stale_step")
            return
        self.perceive(step, *got["pose"], got["detections"])

    def perceive(self, step: int, x: float, y: float, detections: list[tuple[float, float]]) -> None:
        if self.state is None:
            self.state = strategy.initial_state(x, y, self.params)
        else:
            self.state = replace(self.state, x=x, y=y)
        recorded = self.state.tracking
        self.state = strategy.perceive(self.state, detections, step, self.params)
        self.perceived = step
        self.pending = {s: v for s, v in self.pending.items() if s > step}
        sighting = self.state.sighting
        row = messages.BeaconRow(
            self.buoy_id, step, x, y, (sighting.x, sighting.y, sighting.time) if sighting else None, recorded
        )
        self.beacon_pub.publish(messages.beacon_rows_message([messages.beacon_values(row)]))

    def try_decide(self) -> None:
        if self.state is None or self.perceived is None or self.decided == self.perceived:
            return
        step = self.perceived
        beacons = [
            strategy.Beacon(r.sender, r.x, r.y, strategy.Sighting(*r.sighting) if r.sighting else None)
            for r in self.inbox
            if r.sender != self.buoy_id and r.step <= step
        ]
        neighbours = strategy.nearest_neighbours(self.state, beacons, self.params.k)
        self.state = strategy.decide(
            self.state, neighbours, self.params, lambda: uniform(self.key, self.stream, step, 0)
        )
        self.decided = step
        vx, vy = self.state.vx * self.speed_scale, self.state.vy * self.speed_scale
        self.cmd_pub.publish(messages.twist_stamped(vx, vy, self.step_clock.stamp(step)))
        mode = topics.TRACK if self.state.tracking else topics.SEARCH
        if mode != self.mode:
            self.mode = mode
            self.mode_pub.publish(UInt8(data=mode))


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-agent", lambda: [AgentNode()], args)


if __name__ == "__main__":
    sys.exit(main())
