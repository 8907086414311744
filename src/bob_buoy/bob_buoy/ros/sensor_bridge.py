"""The sensor bridge: body-frame contacts on `contacts` (geometry_msgs/PoseArray in `base_link`: x
forward, y left, metres; a range r at bearing b, counter-clockwise from the bow, is x = r cos b,
y = r sin b), with the buoy's heading from `imu` (sensor_msgs/Imu, orientation in ENU as REP 145 has
it) and its position from `pose` (the GPS bridge's) -> `detections` (PoseArray in `map`), stamped with
the contacts' time. Inputs that are malformed, non-finite or in the wrong frame are dropped and
counted by reason on /diagnostics.

    bob-sensor-bridge --ros-args -r __ns:=/bob_3
"""

import sys

from geometry_msgs.msg import PoseArray, PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import Imu

from bob_buoy.frames import heading_of
from bob_buoy.ros.wiring import Counted, now_ns, sensor_subscription
from bob_buoy.sensing import FRAME_PARAM, Detections, SensingRules, SensorCore
from bob_interfaces import topics
from bob_interfaces.params import Param, params_of
from bob_interfaces.ros import diagnostics, messages, qos, spinning
from bob_interfaces.ros.parameters import declare

CONTACTS = "contacts"
IMU = "imu"
RESOLVE_PERIOD_S = 0.1  # ROS clock: contacts that waited max_age_s for their pose are resolved
PARAMETERS: dict[str, Param] = {
    **params_of(SensingRules),
    "body_frame": FRAME_PARAM,
}


def read_stamp(msg, counted: Counted, kind: str) -> int | None:
    ns = messages.ns_of(msg.header.stamp)
    if ns < 0:
        counted.reject(f"{kind}_negative_stamp")
        return None
    return ns


class SensorBridgeNode(Node):
    def __init__(self, namespace: str | None = None, **options) -> None:
        """`options`: rclpy Node options (context, ...), for a host running several buoys."""
        super().__init__("sensor_bridge", namespace=namespace or "", **options)
        value = declare(self, PARAMETERS)
        self.body_frame = value["body_frame"]
        self.core = SensorCore(SensingRules(**{name: value[name] for name in params_of(SensingRules)}))
        self.published = 0
        self.detections_pub = self.create_publisher(PoseArray, topics.DETECTIONS, qos.STEP_QOS)
        self.subscriptions_ = [
            sensor_subscription(self, PoseStamped, topics.POSE, self.on_pose),
            sensor_subscription(self, Imu, IMU, self.on_imu),
            sensor_subscription(self, PoseArray, CONTACTS, self.on_contacts),
        ]
        self.counted = Counted(self, self.state)
        self.counted.rejected = self.core.rejected  # one dictionary: the core counts, the status reports
        self.timer = self.create_timer(RESOLVE_PERIOD_S, lambda: self.publish(self.core.resolve(now_ns(self))))

    def on_pose(self, msg: PoseStamped) -> None:
        if msg.header.frame_id != topics.FRAME:
            self.counted.reject("pose_wrong_frame")
        elif (ns := read_stamp(msg, self.counted, "pose")) is not None:
            p = msg.pose.position
            self.publish(self.core.on_position(ns, p.x, p.y, now_ns(self)))

    def on_imu(self, msg: Imu) -> None:
        q = msg.orientation
        yaw = heading_of(q.x, q.y, q.z, q.w, msg.orientation_covariance[0])
        if isinstance(yaw, str):
            self.counted.reject(yaw)
        elif (ns := read_stamp(msg, self.counted, "imu")) is not None:
            self.publish(self.core.on_heading(ns, yaw, now_ns(self)))

    def on_contacts(self, msg: PoseArray) -> None:
        if msg.header.frame_id != self.body_frame:
            self.counted.reject("contacts_wrong_frame")
        elif (ns := read_stamp(msg, self.counted, "contacts")) is not None:
            points = [(pose.position.x, pose.position.y) for pose in msg.poses]
            self.counted.taken += 1
            self.publish(self.core.on_contacts(ns, points, now_ns(self)))

    def publish(self, detections: list[Detections]) -> None:
        for d in detections:
            self.detections_pub.publish(messages.pose_array(d.points, messages.time_of(d.stamp_ns)))
            self.published += 1

    def state(self) -> tuple[bytes, str, dict[str, object]]:
        values = {"published": self.published, "pending": len(self.core.pending)}
        if self.core.headings.newest is None:
            return diagnostics.WARN, "no heading yet", values
        return diagnostics.OK, f"{self.published} detections published", values


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-sensor-bridge", lambda: [SensorBridgeNode()], args)


if __name__ == "__main__":
    sys.exit(main())
