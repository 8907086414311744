"""The agent node: one buoy's strategy over ROS 2 topics (a thin adapter over bob_agent.core).

Inputs are only what a buoy has: its pose, its detections and the beacons its radio received (the
inbox). Each step it perceives (pose + detections of the step) and broadcasts its beacon, then on its
inbox picks its k nearest among the fresh beacons it holds, decides, and commands a velocity (a later
inbox of the same step decides it again, from the perceived state). Rejected
inputs are counted per reason and published (JSON) on `rejected`, and with the rest of its state on
/diagnostics once a second. Time is ROS time only (sim time in simulation): the step of a message is
its stamp divided by seconds_per_step. Distances on every topic are metres (`metres_per_unit`).

QoS of the inputs (bob_interfaces.qos.AGENT_INPUT_RELIABILITY): pose and detections BEST_EFFORT, so
sensor drivers of either reliability match; the inbox RELIABLE. Each can be set from a params file
through rclpy's QoS overrides, e.g. `qos_overrides./bob_3/pose.subscription.reliability: reliable`.

    bob-agent --ros-args -r __ns:=/bob_3 -p k:=14 -p seed:=7 -p fleet_size:=50 -p arena:=30.0
"""

import re
import sys

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos_overriding_options import InvalidQosOverridesError
from std_msgs.msg import Float64MultiArray, UInt8

from bob_agent.core import AgentCore, Command, ModeChange, Output, Rules
from bob_agent.params import AgentParams
from bob_agent.ros.diagnostics import AgentDiagnostics
from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.node_params import SEED
from bob_interfaces.params import Param, params_of
from bob_interfaces.ros import messages, qos, spinning
from bob_interfaces.ros.counts import CountsTopic
from bob_interfaces.ros.diagnostics import DiagnosticsTopic
from bob_interfaces.ros.parameters import declare
from bob_interfaces.validation import ParameterError

PARAMETERS: dict[str, Param] = {
    **params_of(AgentParams),
    **params_of(Rules),
    "seed": SEED,
    "rate": Param(
        0.0,
        "step on a ROS-time timer at this rate (0: step on each pose+detections pair)",
        unit="Hz",
        low=0.0,
        high=1000.0,
    ),
}
POSE_TYPES = {"pose_stamped": PoseStamped, "odometry": Odometry}
PARAMETERS["pose_type"] = Param(
    "pose_stamped",
    "message type of the pose input: geometry_msgs/PoseStamped, or nav_msgs/Odometry (as robot_localization "
    "publishes it; its pose.pose.position is used)",
    choices=tuple(POSE_TYPES),
)
QOS_POLICIES = ("history", "depth", "reliability")
HELLO_PERIOD_S = 0.2  # steady clock: the readiness hello, until the first step arrives


def core_from(node: Node, value: dict[str, object]) -> AgentCore:
    """The agent's handling core from the node's declared parameter values; ParameterError if inconsistent."""
    buoy_id = value["buoy_id"]
    if buoy_id < 0:
        match = re.fullmatch(r"bob_(\d+)", node.get_namespace().rsplit("/", 1)[-1])
        if not match:
            raise ParameterError("buoy_id", -1, "an index >= 0, or a node namespace ending in bob_<i> to take it from")
        buoy_id = int(match.group(1))
    rules = Rules(**{name: value[name] for name in params_of(Rules)} | {"buoy_id": buoy_id, "timed": value["rate"] > 0})
    core = AgentCore(AgentParams(**{name: value[name] for name in params_of(AgentParams)}), rules, value["seed"])
    if not rules.fleet_size:
        node.get_logger().warning("fleet_size is 0: beacons from any buoy id are used")
    return core


def pose_values(msg: PoseStamped | Odometry) -> tuple[int, str, float, float]:
    """(stamp ns, frame, x, y) of a PoseStamped or (as robot_localization publishes it) an Odometry."""
    position = msg.pose.pose.position if isinstance(msg, Odometry) else msg.pose.position
    return messages.ns_of(msg.header.stamp), msg.header.frame_id, position.x, position.y


def detection_values(msg: PoseArray) -> tuple[int, str, list[tuple[float, float]]]:
    """(stamp ns, frame, points) of the detections."""
    return messages.ns_of(msg.header.stamp), msg.header.frame_id, messages.pose_points(msg)


class AgentPorts:
    """The agent's topics and timers on a node, wired to its core; `active=False` holds every output."""

    def __init__(self, node: Node, core: AgentCore, rate: float, pose_type: str, active: bool = True) -> None:
        self.node, self.core, self.active = node, core, active
        self.gps_lost = self.alone = False  # timer mode: as last noted on /rosout
        self.probes = messages.Probes((topics.POSE, topics.DETECTIONS, topics.INBOX))
        inputs = (
            (POSE_TYPES[pose_type], topics.POSE, lambda m, clock: core.on_pose(*pose_values(m), clock)),
            (PoseArray, topics.DETECTIONS, lambda m, clock: core.on_detections(*detection_values(m), clock)),
            (Float64MultiArray, topics.INBOX, lambda m, clock: core.on_inbox(m.data, clock)),
        )  # first: a bad QoS override fails here, before anything else exists
        self.subscriptions = [self._subscribe(kind, topic, method) for kind, topic, method in inputs]
        profile = qos.STEP_QOS
        self.beacon_pub = node.create_publisher(Float64MultiArray, topics.BEACON, profile)
        self.cmd_pub = node.create_publisher(TwistStamped, topics.CMD_VEL, profile)
        self.mode_pub = node.create_publisher(UInt8, topics.MODE, qos.LATCHED_QOS)
        self.counts = CountsTopic(node, core.rejected)
        hardware_id = node.get_namespace().rsplit("/", 1)[-1]
        self.diagnostics = AgentDiagnostics(node.get_fully_qualified_name(), hardware_id, core)
        self.diagnostics_topic = DiagnosticsTopic(
            node, lambda: self.diagnostics.report(self.active, node.get_clock().now().nanoseconds)
        )
        # Only the handshake and the diagnostics run on the steady clock; stepping never does. The world
        # starts /clock after every node said hello, so a hello timer on sim time would never fire.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.hello_timer = node.create_timer(HELLO_PERIOD_S, self.say_hello, clock=steady)
        self.timers = [self.hello_timer]
        if rate > 0:
            self.timers.append(node.create_timer(1.0 / rate, self.tick))  # the node's ROS clock

    def _subscribe(self, kind: type, topic: str, method):
        """A subscription with the input's default QoS and the params file's overrides; ParameterError
        naming the override if one is not a valid policy value."""
        try:
            return self.node.create_subscription(
                kind, topic, lambda m: self.handle(topic, method, m), qos.agent_input_qos(topic),
                qos_overriding_options=qos.QOS_OVERRIDES,
            )  # fmt: skip
        except (RuntimeError, ValueError, InvalidQosOverridesError) as error:
            name = f"qos_overrides.{self.node.resolve_topic_name(topic)}.subscription"
            raise ParameterError(name, str(error), f"valid values of {', '.join(QOS_POLICIES)}") from error

    def handle(self, topic: str, method, msg) -> None:
        """An input to the core, unless it is the world's probe (noted for the hello). A probe complete
        after the first step means the world declared this buoy dead (its link was down, say) and asks
        it to prove itself again: it answers at once, and rejoins with its memory."""
        if not self.probes.take(topic, msg):
            if self.active:
                self.publish(method(msg, self.node.get_clock().now().nanoseconds))
        elif self.core.perceived is not None and self.probes.complete:
            self.probes.reset()
            self.send_hello()

    def tick(self) -> None:
        if self.active:
            now = self.node.get_clock().now().nanoseconds
            self.publish(self.core.tick(now))
            self.note_failsafes(now)

    def note_failsafes(self, now: int) -> None:
        """A line on /rosout when the GPS is lost or back, and when the agent starts or stops deciding alone."""
        lost, alone = self.core.gps_lost(now), self.core.alone(now)
        if lost != self.gps_lost:
            if lost:
                age = self.core.pose_age_ns(now)
                since = "no pose yet" if age is None else f"the newest pose is {age / 1e9:.1f} s old"
                self.node.get_logger().error(f"GPS lost: {since}: not stepping until a fresh pose")
            else:
                self.node.get_logger().info("GPS back: stepping again")
        if alone != self.alone:
            if alone:
                self.node.get_logger().warning("inbox silent: deciding alone")
            else:
                self.node.get_logger().info("inbox heard again: deciding with the fleet")
        self.gps_lost, self.alone = lost, alone

    def publish(self, outputs: list[Output]) -> None:
        for out in outputs:
            if isinstance(out, BeaconRow):
                self.beacon_pub.publish(messages.beacon_rows_message([beacon_values(out)]))
            elif isinstance(out, Command):
                stamp = messages.step_stamp(self.core.clock, out.step)
                self.cmd_pub.publish(messages.twist_stamped(out.vx, out.vy, stamp))
            elif isinstance(out, ModeChange):
                self.mode_pub.publish(UInt8(data=out.mode))

    def say_hello(self) -> None:
        """Announce readiness on both outputs (a step-0 beacon and a step-0 zero command) once the world's
        probe has arrived on every input: the round trip that proves this node hears and is heard. Until
        the first step arrives."""
        if self.core.perceived is not None:
            self.hello_timer.cancel()
            return
        if self.probes.complete:
            self.send_hello()

    def send_hello(self) -> None:
        """The hello (a step-0 beacon and a step-0 zero command), unless the node holds its outputs."""
        if self.active:
            hello = BeaconRow(self.core.buoy_id, 0, 0.0, 0.0, None, False)
            self.beacon_pub.publish(messages.beacon_rows_message([beacon_values(hello)]))
            self.cmd_pub.publish(messages.twist_stamped(0.0, 0.0, messages.step_stamp(self.core.clock, 0)))

    def hold_station(self) -> None:
        """Stop acting: one zero command stamped with the current ROS time's step, then no more outputs."""
        self.active = False
        step = self.core.clock.step_at(max(self.node.get_clock().now().nanoseconds, 0))
        self.cmd_pub.publish(messages.twist_stamped(0.0, 0.0, messages.step_stamp(self.core.clock, step)))

    def destroy(self) -> None:
        for timer in self.timers:
            self.node.destroy_timer(timer)
        for sub in self.subscriptions:
            self.node.destroy_subscription(sub)
        for pub in (self.beacon_pub, self.cmd_pub, self.mode_pub):
            self.node.destroy_publisher(pub)
        self.counts.destroy()
        self.diagnostics_topic.destroy()


class AgentNode(Node):
    """One buoy's agent; publishes beacon, cmd_vel (m/s), mode and rejected in its namespace."""

    def __init__(self, namespace: str | None = None, **options) -> None:
        """`options`: rclpy Node options (cli_args with remaps, context), for a host running several nodes."""
        super().__init__("agent", namespace=namespace or "", **options)
        self.core = core_from(self, declare(self, PARAMETERS))
        rate, pose_type = self.get_parameter("rate").value, self.get_parameter("pose_type").value
        self.ports = AgentPorts(self, self.core, rate, pose_type)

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
