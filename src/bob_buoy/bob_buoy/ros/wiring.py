"""What every bridge node shares: the ROS clock in ns, the sensor QoS of driver inputs, a counted rejection, a
/diagnostics status built from the node's counts, and optional double-array parameters."""

from collections.abc import Callable, Mapping

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions

from bob_interfaces.ros import diagnostics
from bob_interfaces.ros.diagnostics import DiagnosticsTopic

# Driver inputs (fix, imu, contacts, pose): BEST_EFFORT, which matches BEST_EFFORT and RELIABLE drivers alike;
# each overridable from a params file (`qos_overrides./bob_3/fix.subscription.reliability: reliable`, as a
# lockstep simulation sets them, so no step loses an input).
SENSOR_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)  # fmt: skip


def sensor_subscription(node: Node, kind: type, topic: str, callback):
    """A driver input's subscription: SENSOR_QOS, with the params file's QoS overrides."""
    profile = QoSProfile(history=SENSOR_QOS.history, depth=SENSOR_QOS.depth, reliability=SENSOR_QOS.reliability,
                         durability=SENSOR_QOS.durability)  # fmt: skip
    options = QoSOverridingOptions.with_default_policies()
    return node.create_subscription(kind, topic, callback, profile, qos_overriding_options=options)


def now_ns(node: Node) -> int:
    return node.get_clock().now().nanoseconds


def optional_doubles(node: Node, name: str, description: str) -> list[float] | None:
    """A read-only double-array parameter that may be left unset (None)."""
    node.declare_parameter(name, Parameter.Type.DOUBLE_ARRAY, ParameterDescriptor(description=description,
                                                                                  read_only=True))  # fmt: skip
    try:
        value = node.get_parameter(name).value
    except ParameterUninitializedException:
        return None
    return None if value is None else [float(v) for v in value]


class Counted:
    """Inputs taken and dropped by reason, reported on /diagnostics once a second: WARN while inputs are
    being dropped (more since the last report), else the node's own level and message."""

    def __init__(self, node: Node, state: Callable[[], tuple[bytes, str, Mapping[str, object]]]) -> None:
        self.node, self.state = node, state
        self.rejected: dict[str, int] = {}
        self.reported: dict[str, int] = {}
        self.taken = 0
        self.name = node.get_fully_qualified_name()
        self.hardware_id = node.get_namespace().rsplit("/", 1)[-1] or node.get_name()
        self.topic = DiagnosticsTopic(node, self.report)

    def reject(self, reason: str, count: int = 1) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + count

    def report(self) -> list:
        level, message, values = self.state()
        new = {r: n - self.reported.get(r, 0) for r, n in self.rejected.items() if n > self.reported.get(r, 0)}
        self.reported = dict(self.rejected)
        if new and level == diagnostics.OK:
            level = diagnostics.WARN
            message = "rejected since the last report: " + ", ".join(f"{r} {n}" for r, n in sorted(new.items()))
        counts = {f"rejected.{reason}": n for reason, n in sorted(self.rejected.items())}
        values = {**values, "taken": self.taken, "rejected_total": sum(self.rejected.values()), **counts}
        return [diagnostics.status(level, self.name, message, self.hardware_id, values)]
