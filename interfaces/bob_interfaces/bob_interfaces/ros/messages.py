"""Conversions between messages and model values, with validation of everything that arrives.

A malformed message (wrong shape, non-finite number, bad stamp, a frame other than FRAME) raises
MessageError naming the reason (the checks are bob_interfaces.readings'); nodes drop it and count the
reason, and never crash on it.
"""

import math
from array import array
from collections.abc import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseArray, PoseStamped, Quaternion, TwistStamped
from std_msgs.msg import Float64MultiArray, Header, MultiArrayDimension, MultiArrayLayout, UInt32MultiArray

from bob_interfaces import readings
from bob_interfaces.beacon import BEACON_FIELDS, FIELDS, BeaconRow, MessageError, beacon_row
from bob_interfaces.steps import NS_PER_S, StepClock
from bob_interfaces.topics import FRAME


def time_of(ns: int) -> Time:
    """A ROS Time of `ns` nanoseconds (non-negative)."""
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def ns_of(stamp: Time) -> int:
    return stamp.sec * NS_PER_S + stamp.nanosec


def step_stamp(clock: StepClock, step: int) -> Time:
    """The ROS time of step `step`."""
    return time_of(clock.ns(step))


def yaw_quaternion(yaw: float) -> Quaternion:
    """The orientation turned by `yaw` radians about z (counter-clockwise from x)."""
    return Quaternion(z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def pose_stamped(x: float, y: float, stamp: Time, yaw: float = 0.0) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = FRAME
    msg.pose.position.x = x
    msg.pose.position.y = y
    msg.pose.orientation = yaw_quaternion(yaw)
    return msg


def read_pose(msg: PoseStamped, clock: StepClock, scale: float = 1.0, exact: bool = True) -> tuple[int, float, float]:
    """(step, x, y) in model units (positions divided by metres per unit); `exact=False` takes the
    step a stamp falls in instead of requiring a stamp on a step boundary."""
    return read_position(msg.header, msg.pose.position, clock, scale, exact)


def read_position(
    header: Header, position: Point, clock: StepClock, scale: float = 1.0, exact: bool = True
) -> tuple[int, float, float]:
    """`read_pose` of any stamped message holding a position (PoseStamped, nav_msgs/Odometry)."""
    return readings.position(ns_of(header.stamp), header.frame_id, position.x, position.y, clock, scale, exact)


def pose_array(points: Sequence[tuple[float, float]], stamp: Time, yaws: Sequence[float] | None = None) -> PoseArray:
    """Poses at `points`, each turned by its yaw (none turned without `yaws`)."""
    msg = PoseArray()
    msg.header.stamp = stamp
    msg.header.frame_id = FRAME
    turns = [yaw_quaternion(yaw) for yaw in yaws] if yaws is not None else [Quaternion() for _ in points]
    msg.poses = [
        Pose(position=Point(x=float(x), y=float(y)), orientation=turn)
        for (x, y), turn in zip(points, turns, strict=True)
    ]
    return msg


def read_pose_array(
    msg: PoseArray, clock: StepClock, scale: float = 1.0, exact: bool = True
) -> tuple[int, list[tuple[float, float]]]:
    return readings.positions(ns_of(msg.header.stamp), msg.header.frame_id, pose_points(msg), clock, scale, exact)


def pose_points(msg: PoseArray) -> list[tuple[float, float]]:
    """The (x, y) of each pose, unchecked."""
    return [(p.position.x, p.position.y) for p in msg.poses]


def twist_stamped(vx: float, vy: float, stamp: Time) -> TwistStamped:
    msg = TwistStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = FRAME
    msg.twist.linear.x = vx
    msg.twist.linear.y = vy
    return msg


def read_twist(msg: TwistStamped, clock: StepClock) -> tuple[int, float, float]:
    twist = msg.twist.linear
    return readings.velocity(ns_of(msg.header.stamp), msg.header.frame_id, twist.x, twist.y, clock)


def beacon_rows_message(rows: Sequence[Sequence[float]]) -> Float64MultiArray:
    """A beacon (one row) or an inbox (many rows) as a labelled 2-D Float64MultiArray."""
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label="beacon", size=len(rows), stride=len(rows) * FIELDS),
        MultiArrayDimension(label=",".join(BEACON_FIELDS), size=FIELDS, stride=FIELDS),
    ]
    data = array("d")
    for row in rows:
        data.extend(row)
    msg.data = data
    return msg


def read_beacon_rows(msg: Float64MultiArray) -> list[BeaconRow]:
    """The rows of a beacon or inbox message; any malformed row rejects the whole message."""
    rows = read_beacon_rows_each(msg)
    for row in rows:
        if isinstance(row, MessageError):
            raise row
    return rows


def read_beacon_rows_each(msg: Float64MultiArray) -> list[BeaconRow | MessageError]:
    """Each row of an inbox, or the error that rejects that row alone (a bad shape rejects them all)."""
    data = msg.data
    if len(data) % FIELDS:
        raise MessageError("bad_shape")
    rows: list[BeaconRow | MessageError] = []
    for start in range(0, len(data), FIELDS):
        try:
            rows.append(beacon_row(data[start : start + FIELDS]))
        except MessageError as error:
            rows.append(error)
    return rows


def modes_message(step: int, modes: Sequence[int]) -> UInt32MultiArray:
    """/swarm/modes: data = [step, mode of buoy 0, ..., mode of buoy N-1] (0 search, 1 track, 255 dead)."""
    msg = UInt32MultiArray()
    size = len(modes) + 1
    msg.layout.dim = [MultiArrayDimension(label="step,buoy_modes", size=size, stride=size)]
    msg.data = array("I", [step, *modes])
    return msg


def read_modes(msg: UInt32MultiArray) -> tuple[int, list[int]]:
    return readings.modes(msg.data)


# ---- start-up probes: the world's step-0 messages on a node's inputs, answered by the node's hello ----

PROBE = "probe"


def probe_inbox() -> Float64MultiArray:
    """A start-up probe on an inbox topic: no rows, its one layout dimension labelled PROBE (an inbox never is)."""
    return Float64MultiArray(layout=MultiArrayLayout(dim=[MultiArrayDimension(label=PROBE, size=0, stride=0)]))


def is_probe(msg: PoseStamped | PoseArray | Float64MultiArray) -> bool:
    """Whether `msg` is a start-up probe: a stamped message of step 0 (stamp zero), or `probe_inbox()`."""
    if isinstance(msg, Float64MultiArray):
        return len(msg.data) == 0 and len(msg.layout.dim) == 1 and msg.layout.dim[0].label == PROBE
    return msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 0


class Probes:
    """Which of a node's input topics a start-up probe has arrived on; `complete` once all have."""

    def __init__(self, parts: Sequence[str]) -> None:
        self.parts, self.got = frozenset(parts), set()

    def take(self, part: str, msg: PoseStamped | PoseArray | Float64MultiArray) -> bool:
        """True (and noted) if `msg` is a probe, which the node must not handle as an input."""
        if not is_probe(msg):
            return False
        self.got.add(part)
        return True

    @property
    def complete(self) -> bool:
        return self.got >= self.parts

    def reset(self) -> None:
        """Forget the probes seen (to notice the next complete probe)."""
        self.got.clear()
