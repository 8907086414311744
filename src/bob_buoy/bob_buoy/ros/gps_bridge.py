"""The GPS bridge: sensor_msgs/NavSatFix on `fix` -> the agent's `pose` (geometry_msgs/PoseStamped in
`map`: east/north metres about the datum `datum_lat`, `datum_lon`), stamped with the fix's time.

A fix that is NO_FIX, non-finite, out of range, too uncertain or too far from the datum is dropped and
counted by reason (bob_buoy.gps.REASONS) on /diagnostics.

    bob-gps-bridge --ros-args -r __ns:=/bob_3 -p datum_lat:=59.9 -p datum_lon:=10.7
"""

import sys

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import NavSatFix

from bob_buoy.geodesy import Datum
from bob_buoy.gps import Fix, GpsRules, read_fix
from bob_buoy.ros.wiring import Counted, now_ns, sensor_subscription
from bob_interfaces import topics
from bob_interfaces.params import Param, params_of
from bob_interfaces.ros import diagnostics, messages, qos, spinning
from bob_interfaces.ros.parameters import declare

FIX = "fix"
PARAMETERS: dict[str, Param] = {**params_of(Datum), **params_of(GpsRules)}


class GpsBridgeNode(Node):
    def __init__(self, namespace: str | None = None, **options) -> None:
        """`options`: rclpy Node options (context, ...), for a host running several buoys."""
        super().__init__("gps_bridge", namespace=namespace or "", **options)
        value = declare(self, PARAMETERS)
        self.datum = Datum(**{name: value[name] for name in params_of(Datum)})
        self.rules = GpsRules(**{name: value[name] for name in params_of(GpsRules)})
        self.newest: Fix | None = None
        self.pose_pub = self.create_publisher(PoseStamped, topics.POSE, qos.STEP_QOS)
        self.subscription = sensor_subscription(self, NavSatFix, FIX, self.on_fix)
        self.counted = Counted(self, self.state)

    def on_fix(self, msg: NavSatFix) -> None:
        got = read_fix(
            self.datum, self.rules, messages.ns_of(msg.header.stamp), msg.status.status, msg.latitude, msg.longitude,
            msg.position_covariance, msg.position_covariance_type,
        )  # fmt: skip
        if isinstance(got, str):
            self.counted.reject(got)
            return
        self.counted.taken += 1
        self.newest = got
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = msg.header.stamp, topics.FRAME
        pose.pose.position.x, pose.pose.position.y = got.x, got.y
        pose.pose.orientation.w = 1.0
        self.pose_pub.publish(pose)

    def state(self) -> tuple[bytes, str, dict[str, object]]:
        if self.newest is None:
            return diagnostics.WARN, "no fix yet", {"fix_age_s": "none"}
        age = (now_ns(self) - self.newest.stamp_ns) / 1e9
        values = {"fix_age_s": age, "x_m": self.newest.x, "y_m": self.newest.y}
        return diagnostics.OK, f"fix at ({self.newest.x:.1f}, {self.newest.y:.1f}) m, {age:.1f} s old", values


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-gps-bridge", lambda: [GpsBridgeNode()], args)


if __name__ == "__main__":
    sys.exit(main())
