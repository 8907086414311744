"""The safety gate between the agent and the drive: the agent's `cmd_vel` (map frame) -> `cmd_vel_gated`,
passed on unchanged or overridden by the gate's rules (bob_buoy.gate: emergency stop, operator hold,
stale pose, geofence, return to point). Each rule in force is a state on /diagnostics, and each change
of rule and each operator command a line on /rosout.

Services (std_srvs/SetBool, `data: true` engages, `false` releases), under the node's name:
`gate/estop`, `gate/hold`, `gate/return` (to the point last sent on `return_point`, a
geometry_msgs/PointStamped in `map`, else `home`, else where the buoy is). While a rule overrides the
agent the gate also sends its command `rate` times a second of ROS time (0: only in answer to the
agent's commands, as a lockstep simulation wants).

    bob-gate --ros-args -r __ns:=/bob_3 -p datum_lat:=59.9 -p datum_lon:=10.7 \
        -p "geofence:=[59.90, 10.70, 59.91, 10.70, 59.91, 10.72, 59.90, 10.72]"
    ros2 service call /bob_3/gate/hold std_srvs/srv/SetBool "{data: true}"
"""

import math
import sys

from geometry_msgs.msg import PointStamped, PoseStamped, TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import SetBool

from bob_buoy.gate import RATE, Change, Gate, GateRules
from bob_buoy.geodesy import Datum, check_latitude, check_longitude
from bob_buoy.geofence import Geofence
from bob_buoy.ros.wiring import Counted, now_ns, optional_doubles, sensor_subscription
from bob_interfaces import topics
from bob_interfaces.params import Param, params_of
from bob_interfaces.ros import diagnostics, messages, qos, spinning
from bob_interfaces.ros.parameters import declare
from bob_interfaces.validation import ParameterError

CMD_VEL_GATED = "cmd_vel_gated"
RETURN_POINT = "return_point"
EVALUATE_PERIOD_S = 0.25  # steady clock: a rule that changes with time (a pose going stale) is noticed
PARAMETERS: dict[str, Param] = {
    **params_of(Datum),
    **params_of(GateRules),
    "rate": RATE,
}
GEOFENCE_HELP = "the geofence, a simple polygon: [lat0, lon0, lat1, lon1, ...] in degrees (unset: none)"
HOME_HELP = "the point `return` goes to without a return_point: [lat, lon] in degrees (unset: where the buoy is)"
LEVELS = {
    "agent": diagnostics.OK, "return_to_point": diagnostics.OK, "geofence": diagnostics.WARN,
    "operator_hold": diagnostics.WARN, "pose_stale": diagnostics.ERROR, "emergency_stop": diagnostics.ERROR,
}  # fmt: skip


def gate_from(node: Node) -> Gate:
    value = declare(node, PARAMETERS)
    datum = Datum(**{name: value[name] for name in params_of(Datum)})
    flat = optional_doubles(node, "geofence", GEOFENCE_HELP)
    fence = None if flat is None else Geofence.from_geodetic("geofence", flat, datum)
    home = optional_doubles(node, "home", HOME_HELP)
    if home is not None:
        if len(home) != 2:
            raise ParameterError("home", home, "[lat, lon] in degrees")
        home = datum.to_map(check_latitude("home", home[0]), check_longitude("home", home[1]))
    return Gate(GateRules(**{name: value[name] for name in params_of(GateRules)}), fence, home)


class GateNode(Node):
    def __init__(self, namespace: str | None = None, **options) -> None:
        """`options`: rclpy Node options (context, ...), for a host running several buoys."""
        super().__init__("gate", namespace=namespace or "", **options)
        self.gate = gate_from(self)
        self.rate = self.get_parameter("rate").value
        self.gated_pub = self.create_publisher(TwistStamped, CMD_VEL_GATED, qos.STEP_QOS)
        self.subscriptions_ = [
            sensor_subscription(self, PoseStamped, topics.POSE, self.on_pose),
            self.create_subscription(TwistStamped, topics.CMD_VEL, self.on_command, qos.STEP_QOS),
            self.create_subscription(PointStamped, RETURN_POINT, self.on_return_point, qos.STEP_QOS),
        ]
        self.service_handles = [
            self.create_service(SetBool, f"~/{name}", lambda req, res, name=name: self.on_service(name, req, res))
            for name in ("estop", "hold", "return")
        ]
        self.counted = Counted(self, self.state)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.timers_ = [self.create_timer(EVALUATE_PERIOD_S, self.evaluate, clock=steady)]
        if self.rate > 0:
            self.timers_.append(self.create_timer(1.0 / self.rate, self.override))
        self.get_logger().info(f"gate up: {self.gate.why}")

    # ---- inputs ----

    def on_pose(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        if msg.header.frame_id != topics.FRAME:
            self.counted.reject("pose_wrong_frame")
        elif not (math.isfinite(p.x) and math.isfinite(p.y)):
            self.counted.reject("pose_non_finite")
        else:
            self.gate.on_pose(messages.ns_of(msg.header.stamp), p.x, p.y)

    def on_command(self, msg: TwistStamped) -> None:
        v = msg.twist.linear
        if msg.header.frame_id != topics.FRAME:
            self.counted.reject("command_wrong_frame")
            agent = None
        elif not (math.isfinite(v.x) and math.isfinite(v.y)):
            self.counted.reject("command_non_finite")
            agent = None
        else:
            self.counted.taken += 1
            agent = (v.x, v.y)
        command, change = self.gate.command(now_ns(self), messages.ns_of(msg.header.stamp), agent)
        self.log(change)
        if command is None:  # a bad agent command and no rule to replace it: hold still
            command = self.gate.command(now_ns(self), messages.ns_of(msg.header.stamp), (0.0, 0.0))[0]
        self.send(command.stamp_ns, command.vx, command.vy)

    def on_return_point(self, msg: PointStamped) -> None:
        if msg.header.frame_id != topics.FRAME or not (math.isfinite(msg.point.x) and math.isfinite(msg.point.y)):
            self.counted.reject("return_point_bad")
            return
        self.gate.set_return_point(msg.point.x, msg.point.y)
        self.get_logger().info(f"return point set: ({msg.point.x:.2f}, {msg.point.y:.2f}) m")

    def on_service(self, name: str, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        engaged = bool(request.data)
        if name == "estop":
            self.gate.set_estop(engaged)
            what = "emergency stop " + ("engaged" if engaged else "released")
        elif name == "hold":
            self.gate.set_hold(engaged)
            what = "operator hold " + ("engaged" if engaged else "released")
        else:
            what = self.gate.set_return(engaged)
        self.get_logger().warning(f"operator command on {self.get_fully_qualified_name()}/{name}: {what}")
        self.evaluate()
        response.success, response.message = True, f"{what}; rule now: {self.gate.rule} ({self.gate.why})"
        return response

    # ---- outputs ----

    def evaluate(self) -> None:
        self.log(self.gate.evaluate(now_ns(self)))

    def override(self) -> None:
        now = now_ns(self)
        command, change = self.gate.command(now, now, None)
        self.log(change)
        if command is not None:
            self.send(command.stamp_ns, command.vx, command.vy)

    def send(self, stamp: int, vx: float, vy: float) -> None:
        self.gated_pub.publish(messages.twist_stamped(vx, vy, messages.time_of(stamp)))

    def log(self, change: Change | None) -> None:
        if change is None:
            return
        line = f"gate: {change.previous} -> {change.rule}: {change.why}"
        if LEVELS[change.rule] == diagnostics.OK:
            self.get_logger().info(line)
        else:
            self.get_logger().warning(line)

    def state(self) -> tuple[bytes, str, dict[str, object]]:
        gate, now = self.gate, now_ns(self)
        age = gate.pose_age_ns(now)
        values = {
            "rule": gate.rule, "estop": gate.estop, "hold": gate.hold, "returning": gate.returning,
            "pose_age_s": "none" if age is None else age / 1e9,
            "geofence_depth_m": "none" if gate.geofence is None or gate.pose is None
            else gate.geofence.depth(gate.pose[1:]),
            "return_point": "none" if gate.return_point is None else "{:.2f}, {:.2f}".format(*gate.return_point),
        }  # fmt: skip
        return LEVELS[gate.rule], f"{gate.rule}: {gate.why}", values


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-gate", lambda: [GateNode()], args)


if __name__ == "__main__":
    sys.exit(main())
