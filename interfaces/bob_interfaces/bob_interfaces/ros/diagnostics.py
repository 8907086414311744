"""/diagnostics (diagnostic_msgs/DiagnosticArray) as the agents and the world publish it: one array per
period on the steady clock (never per step), each status's values as key/value strings."""

from collections.abc import Callable, Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from bob_interfaces import topics
from bob_interfaces.ros import qos

PERIOD_S = 1.0
OK, WARN, ERROR, STALE = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR, DiagnosticStatus.STALE
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}
REPULSION_RADIUS = "repulsion_radius_m"  # an agent status's value: its repulsion radius R_i, in metres


def status(level: bytes, name: str, message: str, hardware_id: str, values: Mapping[str, object]) -> DiagnosticStatus:
    """One DiagnosticStatus; floats are written with repr (round-trips), booleans as true/false."""

    def text(value: object) -> str:
        if isinstance(value, bool):
            return str(value).lower()
        return repr(value) if isinstance(value, float) else str(value)

    return DiagnosticStatus(
        level=level, name=name, message=message, hardware_id=hardware_id,
        values=[KeyValue(key=key, value=text(value)) for key, value in values.items()],
    )  # fmt: skip


class DiagnosticsTopic:
    """Publishes `report()` (the node's statuses) on /diagnostics every `period` seconds of steady time,
    stamped with the node's ROS time."""

    def __init__(self, node: Node, report: Callable[[], list[DiagnosticStatus]], period: float = PERIOD_S) -> None:
        self.node, self.report = node, report
        self.publisher = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.DIAGNOSTICS_QOS)
        self.timer = node.create_timer(period, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self) -> None:
        msg = DiagnosticArray(status=self.report())
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.publisher.publish(msg)

    def destroy(self) -> None:
        self.node.destroy_timer(self.timer)
        self.node.destroy_publisher(self.publisher)
