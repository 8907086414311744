"""The agent node: one buoy's strategy over ROS 2 topics (a thin adapter over bob_agent.handling).

Inputs are only what a buoy has: its pose, its detections and the beacons its radio received (the
inbox). Each step it perceives (pose + detections of the step) and broadcasts its beacon, then on its
inbox picks its k nearest among the fresh beacons it holds, decides, and commands a velocity (a later
inbox of the same step decides it again, from the perceived state). Rejected
inputs are counted per reason and published (JSON) on `rejected`. Time is ROS time only (sim time in
simulation): the step of a message is its stamp divided by seconds_per_step.

    bob-agent --ros-args -r __ns:=/bob_3 -p k:=14 -p seed:=7 -p fleet_size:=50 -p arena:=30.0
"""

import json
import re
import sys

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, String, UInt8

from bob_agent.handling import AgentCore, Command, ModeChange, Output, Rules
from bob_agent.params import SPEED_RULES, AgentParams
from bob_interfaces import messages, spinning, topics
from bob_interfaces.ros_params import BIG, declare, floating, integer, text
from bob_interfaces.validation import ParameterError

DEFAULTS = AgentParams()
RULES = Rules(buoy_id=0)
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
    "rate": floating(0.0, "step on a ROS-time timer at this rate in Hz (0: step on each pose+detections)", 0.0, 1000.0),
    "fleet_size": integer(
        RULES.fleet_size, "buoys in the fleet: beacons from other ids are rejected (0: any id)", 0, 1_000_000
    ),
    "arena": floating(
        RULES.arena,
        "side of the square arena centred on the origin, model units; positions outside it are rejected (0: no bound)",
        0.0,
        BIG,
    ),
    "beacon_max_age": integer(
        RULES.beacon_max_age, "steps a received beacon stays usable; older ones are rejected or forgotten", 0, 1_000_000
    ),
}
STRATEGY_FIELDS = [f for f in AgentParams.__dataclass_fields__ if f in PARAMETERS]
HELLO_PERIOD_S = 0.2  # steady clock: the readiness hello, until the first step arrives
COUNTS_PERIOD_S = 0.5  # steady clock: publish the rejection counts at most this often, when they change


def core_from(node: Node) -> AgentCore:
    """The agent's handling core from the node's (declared) parameters; ParameterError if inconsistent."""
    value = {name: node.get_parameter(name).value for name in PARAMETERS}
    buoy_id = value["buoy_id"]
    if buoy_id < 0:
        match = re.fullmatch(r"/bob_(\d+)", node.get_namespace())
        if not match:
            raise ParameterError("buoy_id", -1, "an index >= 0, or a node namespace /bob_<i> to take it from")
        buoy_id = int(match.group(1))
    rules = Rules(
        buoy_id=buoy_id,
        fleet_size=value["fleet_size"],
        arena=value["arena"],
        beacon_max_age=value["beacon_max_age"],
        metres_per_unit=value["metres_per_unit"],
        seconds_per_step=value["seconds_per_step"],
        timed=value["rate"] > 0,
    )
    core = AgentCore(AgentParams(**{name: value[name] for name in STRATEGY_FIELDS}), rules, value["seed"])
    if not rules.fleet_size:
        node.get_logger().warning("fleet_size is 0: beacons from any buoy id are used")
    return core


class AgentPorts:
    """The agent's topics and timers on a node, wired to its core; `active=False` holds every output."""

    def __init__(self, node: Node, core: AgentCore, rate: float, active: bool = True) -> None:
        self.node, self.core, self.active = node, core, active
        self.published_counts: dict[str, int] = {}
        qos = topics.STEP_QOS
        self.beacon_pub = node.create_publisher(Float64MultiArray, topics.BEACON, qos)
        self.cmd_pub = node.create_publisher(TwistStamped, topics.CMD_VEL, qos)
        self.mode_pub = node.create_publisher(UInt8, topics.MODE, topics.LATCHED_QOS)
        self.rejected_pub = node.create_publisher(String, topics.REJECTED, topics.LATCHED_QOS)
        self.subscriptions = [
            node.create_subscription(PoseStamped, topics.POSE, lambda m: self.handle(core.on_pose, m), qos),
            node.create_subscription(PoseArray, topics.DETECTIONS, lambda m: self.handle(core.on_detections, m), qos),
            node.create_subscription(Float64MultiArray, topics.INBOX, lambda m: self.handle(core.on_inbox, m), qos),
        ]
        # Only the handshake and the diagnostics run on the steady clock; stepping never does. The world
        # starts /clock after every node said hello, so a hello timer on sim time would never fire.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.hello_timer = node.create_timer(HELLO_PERIOD_S, self.say_hello, clock=steady)
        self.timers = [self.hello_timer, node.create_timer(COUNTS_PERIOD_S, self.publish_counts, clock=steady)]
        if rate > 0:
            self.timers.append(node.create_timer(1.0 / rate, self.tick))  # the node's ROS clock

    def handle(self, method, msg) -> None:
        if self.active:
            self.publish(method(msg))

    def tick(self) -> None:
        if self.active:
            self.publish(self.core.tick(self.node.get_clock().now().nanoseconds))

    def publish(self, outputs: list[Output]) -> None:
        for out in outputs:
            if isinstance(out, messages.BeaconRow):
                self.beacon_pub.publish(messages.beacon_rows_message([messages.beacon_values(out)]))
            elif isinstance(out, Command):
                self.cmd_pub.publish(messages.twist_stamped(out.vx, out.vy, self.core.clock.stamp(out.step)))
            elif isinstance(out, ModeChange):
                self.mode_pub.publish(UInt8(data=out.mode))

    def say_hello(self) -> None:
        """Announce readiness (a step-0 beacon) once the world listens, until the first step arrives."""
        if self.core.perceived is not None:
            self.hello_timer.cancel()
            return
        matched = self.beacon_pub.get_subscription_count() > 0 and self.cmd_pub.get_subscription_count() > 0
        if self.active and matched:
            hello = messages.BeaconRow(self.core.buoy_id, 0, 0.0, 0.0, None, False)
            self.beacon_pub.publish(messages.beacon_rows_message([messages.beacon_values(hello)]))

    def publish_counts(self) -> None:
        if self.core.rejected != self.published_counts:
            self.published_counts = dict(self.core.rejected)
            self.rejected_pub.publish(String(data=json.dumps(self.published_counts, sort_keys=True)))

    def hold_station(self) -> None:
        """Stop acting: one zero command stamped with the current ROS time's step, then no more outputs."""
        self.active = False
        step = self.core.clock.step_at(max(self.node.get_clock().now().nanoseconds, 0))
        self.cmd_pub.publish(messages.twist_stamped(0.0, 0.0, self.core.clock.stamp(step)))

    def destroy(self) -> None:
        for timer in self.timers:
            self.node.destroy_timer(timer)
        for sub in self.subscriptions:
            self.node.destroy_subscription(sub)
        for pub in (self.beacon_pub, self.cmd_pub, self.mode_pub, self.rejected_pub):
            self.node.destroy_publisher(pub)


class AgentNode(Node):
    """One buoy's agent; publishes beacon, cmd_vel (m/s), mode and rejected in its namespace."""

    def __init__(self, namespace: str | None = None) -> None:
        super().__init__("agent", namespace=namespace or "")
        declare(self, PARAMETERS)
        self.core = core_from(self)
        self.ports = AgentPorts(self, self.core, self.get_parameter("rate").value)

    @property
    def buoy_id(self) -> int:
        return self.core.buoy_id

    @property
    def params(self) -> AgentParams:
        return self.core.params


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-agent", lambda: [AgentNode()], args)


if __name__ == "__main__":
    sys.exit(main())
