"""A buoy's bridges and gate in this process, with a stand-in for its drivers and its agent: a GPS that
publishes NavSatFix, an IMU, a contact sensor, an agent's cmd_vel; and what comes out (pose,
detections, cmd_vel_gated, drive_cmd, /diagnostics), on a domain of its own."""

import math
import time
from collections.abc import Callable

import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose, PoseArray, PoseStamped, Twist, TwistStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import Imu, NavSatFix
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

from bob_buoy.geodesy import Datum
from bob_buoy.ros.drive_bridge import DriveBridgeNode
from bob_buoy.ros.gate_node import GateNode
from bob_buoy.ros.gps_bridge import GpsBridgeNode
from bob_buoy.ros.sensor_bridge import SensorBridgeNode
from bob_interfaces.ros import messages, qos

NAMESPACE = "/bob_3"
RELIABLE = qos.STEP_QOS


class Bench:
    def __init__(self, params: dict[str, dict], datum: Datum, tmp_path, domain_id: int) -> None:
        path = tmp_path / "params.yaml"
        path.write_text(yaml.safe_dump({f"{NAMESPACE}/{n}": {"ros__parameters": p} for n, p in params.items()}))
        self.context = rclpy.Context()
        rclpy.init(args=["bench", "--ros-args", "--params-file", str(path)], context=self.context, domain_id=domain_id)
        self.datum, self.domain_id = datum, domain_id
        made = [GpsBridgeNode, SensorBridgeNode, DriveBridgeNode, GateNode]
        self.nodes = [cls(NAMESPACE, context=self.context) for cls in made]
        self.gate = self.nodes[3]
        self.node = Node("bench", namespace=NAMESPACE, context=self.context)
        pub = self.node.create_publisher
        self.fix_pub, self.imu_pub = pub(NavSatFix, "fix", RELIABLE), pub(Imu, "imu", RELIABLE)
        self.contacts_pub, self.cmd_pub = pub(PoseArray, "contacts", RELIABLE), pub(TwistStamped, "cmd_vel", RELIABLE)
        self.got: dict[str, list] = {key: [] for key in ("pose", "detections", "cmd_vel_gated", "drive_cmd", "diag",
                                                         "beacon", "cmd_vel")}  # fmt: skip
        for kind, topic in ((PoseStamped, "pose"), (PoseArray, "detections"), (TwistStamped, "cmd_vel_gated"),
                            (Twist, "drive_cmd"), (DiagnosticArray, "/diagnostics"), (Float64MultiArray, "beacon"),
                            (TwistStamped, "cmd_vel")):  # fmt: skip
            key = "diag" if topic == "/diagnostics" else topic
            self.node.create_subscription(kind, topic, lambda m, key=key: self.got[key].append(m), RELIABLE)
        self.clients = {n: self.node.create_client(SetBool, f"gate/{n}") for n in ("estop", "hold", "return")}
        self.executor = SingleThreadedExecutor(context=self.context)
        for node in [*self.nodes, self.node]:
            self.executor.add_node(node)

    def now(self):
        return self.node.get_clock().now()

    def spin(self, seconds: float, every: Callable[[], None] | None = None, period: float = 0.1) -> None:
        """Spin for `seconds`, calling `every` each `period`."""
        end, next_call = time.monotonic() + seconds, 0.0
        while time.monotonic() < end:
            if every is not None and time.monotonic() >= next_call:
                every()
                next_call = time.monotonic() + period
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, done: Callable[[], bool], timeout: float = 10.0, every=None) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if done():
                return True
            self.spin(0.05, every)
        return done()

    def publish_fix(self, east: float, north: float, status: int = 0) -> None:
        lat, lon = self.datum.to_geodetic(east, north)
        msg = NavSatFix(latitude=lat, longitude=lon, position_covariance_type=1)
        msg.position_covariance = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
        msg.status.status = status
        msg.header.stamp, msg.header.frame_id = self.now().to_msg(), "gps"
        self.fix_pub.publish(msg)

    def publish_heading(self, yaw: float) -> None:
        msg = Imu()
        msg.orientation.z, msg.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        msg.header.stamp, msg.header.frame_id = self.now().to_msg(), "imu"
        self.imu_pub.publish(msg)

    def publish_contacts(self, points: list[tuple[float, float]], frame: str = "base_link") -> None:
        msg = PoseArray()
        msg.header.stamp, msg.header.frame_id = self.now().to_msg(), frame
        msg.poses = [Pose() for _ in points]
        for pose, (x, y) in zip(msg.poses, points, strict=True):
            pose.position.x, pose.position.y = x, y
        self.contacts_pub.publish(msg)

    def publish_command(self, vx: float, vy: float) -> None:
        ns = self.now().nanoseconds
        self.cmd_pub.publish(messages.twist_stamped(vx, vy, messages.time_of(ns)))

    def call(self, service: str, data: bool) -> SetBool.Response:
        client = self.clients[service]
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetBool.Request(data=data))
        assert self.spin_until(future.done), service
        return future.result()

    def status(self, name: str) -> dict | None:
        """The newest /diagnostics status of node `name` (relative to the namespace): level, message, values."""
        for array in reversed(self.got["diag"]):
            for status in array.status:
                if status.name == f"{NAMESPACE}/{name}":
                    return {"level": status.level, "message": status.message,
                            "values": {kv.key: kv.value for kv in status.values}}  # fmt: skip
        return None

    def close(self) -> None:
        for node in [*self.nodes, self.node]:
            self.executor.remove_node(node)
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)
