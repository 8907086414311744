"""The simulated hardware of one buoy, as a node between the world and the buoy's bridges: the world's pose
and detections of the buoy (in `map`, with the sensing model's noise) become the drivers' NavSatFix (`fix`,
latitude/longitude about the datum), Imu (`imu`, the hull's heading) and body-frame contacts (`contacts`, in
`base_link`), each stamped as the world stamped the step; the drive bridge's body-frame command
(`drive_cmd`, a TwistStamped in `base_link`) becomes the world's map-frame `cmd_vel` of that step
(bob_sim.world.drivers: the hull turns by yaw rate x step, then runs at the forward speed). The world's
start-up probes pass through as step-0 messages, and the buoy's hello comes back the same way.

A fault to rehearse: `sim_drivers/gps` (std_srvs/SetBool, `data: false`) stops the GPS (no more fixes),
`data: true` starts it again."""

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.node import Node
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus
from std_srvs.srv import SetBool

from bob_buoy.frames import BODY_FRAME
from bob_buoy.geodesy import Datum
from bob_interfaces import topics
from bob_interfaces.ros import messages, qos
from bob_sim.world.drivers import SimDrivers

FIX, IMU, CONTACTS, DRIVE_CMD = "fix", "imu", "contacts", "drive_cmd"
UNKNOWN_ORIENTATION_COVARIANCE = [0.0] * 9  # an orientation is given (-1 in [0] would say none is)


class SimDriverNode(Node):
    """Buoy `index`'s GPS, IMU, contact sensor and drive, in its namespace."""

    def __init__(self, index: int, namespace: str, datum: Datum, seconds_per_step: float, **options) -> None:
        super().__init__("sim_drivers", namespace=namespace, **options)
        self.drivers = SimDrivers(1, datum, metres_per_unit=1.0, seconds_per_step=seconds_per_step)
        self.seconds = seconds_per_step
        self.poses: dict[int, tuple[float, float]] = {}  # stamp ns -> the world's pose of the buoy (m)
        profile = qos.STEP_QOS
        self.fix_pub = self.create_publisher(NavSatFix, FIX, profile)
        self.imu_pub = self.create_publisher(Imu, IMU, profile)
        self.contacts_pub = self.create_publisher(PoseArray, CONTACTS, profile)
        self.cmd_pub = self.create_publisher(TwistStamped, topics.CMD_VEL, profile)
        self.gps_on = True
        self.gps_service = self.create_service(SetBool, "~/gps", self.on_gps)
        self.subs = [
            self.create_subscription(PoseStamped, topics.POSE, self.on_pose, profile),
            self.create_subscription(PoseArray, topics.DETECTIONS, self.on_detections, profile),
            self.create_subscription(TwistStamped, DRIVE_CMD, self.on_drive, profile),
        ]

    def on_pose(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        self.poses = {messages.ns_of(msg.header.stamp): (p.x, p.y)} | {
            ns: q for ns, q in self.poses.items() if ns > messages.ns_of(msg.header.stamp) - 10**10
        }  # the last ten seconds
        lat, lon = self.drivers.fix((p.x, p.y))
        fix = NavSatFix(latitude=lat, longitude=lon, position_covariance_type=NavSatFix.COVARIANCE_TYPE_UNKNOWN)
        fix.status.status = NavSatStatus.STATUS_FIX  # (a NavSatFix's default status is unknown)
        fix.header.stamp, fix.header.frame_id = msg.header.stamp, "gps"
        imu = Imu(orientation_covariance=UNKNOWN_ORIENTATION_COVARIANCE)
        q = imu.orientation
        q.x, q.y, q.z, q.w = self.drivers.orientation(0)
        imu.header.stamp, imu.header.frame_id = msg.header.stamp, BODY_FRAME
        self.imu_pub.publish(imu)
        if self.gps_on:
            self.fix_pub.publish(fix)

    def on_gps(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self.gps_on = bool(request.data)
        response.success, response.message = True, "GPS " + ("on" if self.gps_on else "off")
        self.get_logger().warning(f"simulated fault: {response.message}")
        return response

    def on_detections(self, msg: PoseArray) -> None:
        position = self.poses.get(messages.ns_of(msg.header.stamp))
        if position is None:  # the world publishes a step's pose before its detections
            self.get_logger().warning("detections without the pose of their step: dropped")
            return
        points = self.drivers.contacts(0, position, messages.pose_points(msg))
        contacts = messages.pose_array(points, msg.header.stamp)
        contacts.header.frame_id = BODY_FRAME
        self.contacts_pub.publish(contacts)

    def on_drive(self, msg: TwistStamped) -> None:
        dx, dy = self.drivers.drive(0, msg.twist.linear.x, msg.twist.angular.z)
        self.cmd_pub.publish(messages.twist_stamped(dx / self.seconds, dy / self.seconds, msg.header.stamp))
