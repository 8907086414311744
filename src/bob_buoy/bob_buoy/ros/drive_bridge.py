"""The drive bridge: the gate's map-frame velocity on `cmd_vel_gated` (geometry_msgs/TwistStamped,
east/north m/s) and the heading from `imu` -> `drive_cmd`, a body-frame geometry_msgs/Twist for a
differential-thrust drive (`linear.x` forward speed in m/s, `angular.z` yaw rate in rad/s), within the
drive's speed and turn limits (bob_buoy.drive). With `stamped:=true` it is a TwistStamped in
`base_link` carrying the command's stamp (as Jazzy's ros2_control drive controllers take it).
Without a heading at most `max_heading_age_s` old the command is zero (counted `no_heading`).

    bob-drive-bridge --ros-args -r __ns:=/bob_3 -p max_speed:=1.5 -p max_yaw_rate:=0.4
"""

import math
import sys

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.node import Node
from sensor_msgs.msg import Imu

from bob_buoy.drive import STAMPED, DriveRules, body_command
from bob_buoy.frames import BODY_FRAME, heading_of
from bob_buoy.ros.wiring import Counted, now_ns, sensor_subscription
from bob_interfaces import topics
from bob_interfaces.params import Param, params_of
from bob_interfaces.ros import diagnostics, messages, qos, spinning
from bob_interfaces.ros.parameters import declare

CMD_VEL_GATED = "cmd_vel_gated"
DRIVE_CMD = "drive_cmd"
IMU = "imu"
PARAMETERS: dict[str, Param] = {
    **params_of(DriveRules),
    "stamped": STAMPED,
}


class DriveBridgeNode(Node):
    def __init__(self, namespace: str | None = None, **options) -> None:
        """`options`: rclpy Node options (context, ...), for a host running several buoys."""
        super().__init__("drive_bridge", namespace=namespace or "", **options)
        value = declare(self, PARAMETERS)
        self.rules = DriveRules(**{name: value[name] for name in params_of(DriveRules)})
        self.stamped = value["stamped"]
        self.max_age_ns = round(self.rules.max_heading_age_s * 1e9)
        self.heading: tuple[int, float] | None = None  # stamp ns, yaw
        self.last: tuple[float, float] = (0.0, 0.0)
        self.drive_pub = self.create_publisher(TwistStamped if self.stamped else Twist, DRIVE_CMD, qos.STEP_QOS)
        self.subscriptions_ = [
            sensor_subscription(self, Imu, IMU, self.on_imu),
            self.create_subscription(TwistStamped, CMD_VEL_GATED, self.on_command, qos.STEP_QOS),
        ]
        self.counted = Counted(self, self.state)

    def on_imu(self, msg: Imu) -> None:
        q = msg.orientation
        yaw = heading_of(q.x, q.y, q.z, q.w, msg.orientation_covariance[0])
        if isinstance(yaw, str):
            self.counted.reject(yaw)
            return
        ns = messages.ns_of(msg.header.stamp)
        if self.heading is None or ns >= self.heading[0]:
            self.heading = (ns, yaw)

    def on_command(self, msg: TwistStamped) -> None:
        vx, vy = msg.twist.linear.x, msg.twist.linear.y
        if msg.header.frame_id != topics.FRAME:
            self.counted.reject("command_wrong_frame")
            return
        if not (math.isfinite(vx) and math.isfinite(vy)):
            self.counted.reject("command_non_finite")
            forward = yaw_rate = 0.0
        elif self.heading is None or now_ns(self) - self.heading[0] > self.max_age_ns:
            self.counted.reject("no_heading")
            forward = yaw_rate = 0.0
        else:
            self.counted.taken += 1
            forward, yaw_rate = body_command(self.rules, vx, vy, self.heading[1])
        self.last = (forward, yaw_rate)
        twist = Twist()
        twist.linear.x, twist.angular.z = forward, yaw_rate
        if not self.stamped:
            self.drive_pub.publish(twist)
            return
        out = TwistStamped(twist=twist)
        out.header.stamp, out.header.frame_id = msg.header.stamp, BODY_FRAME
        self.drive_pub.publish(out)

    def state(self) -> tuple[bytes, str, dict[str, object]]:
        values = {"forward_mps": self.last[0], "yaw_rate_rps": self.last[1]}
        if self.heading is None:
            return diagnostics.WARN, "no heading yet", values
        return diagnostics.OK, f"forward {self.last[0]:.2f} m/s, turning {self.last[1]:.2f} rad/s", values


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-drive-bridge", lambda: [DriveBridgeNode()], args)


if __name__ == "__main__":
    sys.exit(main())
