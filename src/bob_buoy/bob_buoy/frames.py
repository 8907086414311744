"""The buoy's frames: `map` (x east, y north, yaw counter-clockwise from east) and the body frame
`base_link` (REP 103: x forward, y left). The heading is the body's yaw in `map`, as an IMU that follows
REP 145 reports its orientation (ENU: yaw 0 facing east)."""

import math

BODY_FRAME = "base_link"


def yaw_of(x: float, y: float, z: float, w: float) -> float:
    """The yaw (rotation about z) of an orientation quaternion, in (-pi, pi]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wrap(angle: float) -> float:
    """`angle` in (-pi, pi]."""
    wrapped = math.remainder(angle, math.tau)
    return math.pi if wrapped == -math.pi else wrapped


def body_to_map(x: float, y: float, yaw: float, forward: float, left: float) -> tuple[float, float]:
    """The map position of a point `forward`, `left` of a body at (x, y) heading `yaw`."""
    c, s = math.cos(yaw), math.sin(yaw)
    return x + c * forward - s * left, y + s * forward + c * left


def map_to_body(x: float, y: float, yaw: float, px: float, py: float) -> tuple[float, float]:
    """(forward, left) of the map point (px, py) seen from a body at (x, y) heading `yaw`."""
    c, s, dx, dy = math.cos(yaw), math.sin(yaw), px - x, py - y
    return c * dx + s * dy, -s * dx + c * dy


def range_bearing(forward: float, left: float) -> tuple[float, float]:
    """Range (m) and bearing (rad, counter-clockwise from the bow) of a body-frame point."""
    return math.hypot(forward, left), math.atan2(left, forward)


QUATERNION_TOLERANCE = 1e-3  # a unit quaternion's norm may be off 1 by this much (float32 drivers)


def heading_of(x: float, y: float, z: float, w: float, yaw_variance: float) -> float | str:
    """The yaw of an IMU's orientation, or why there is none: `imu_no_orientation` (sensor_msgs/Imu marks an
    IMU without an orientation estimate with a covariance whose first element is -1), `imu_non_finite`,
    `imu_bad_quaternion` (not of unit norm)."""
    if yaw_variance == -1.0:
        return "imu_no_orientation"
    if not all(math.isfinite(v) for v in (x, y, z, w)):
        return "imu_non_finite"
    if abs(math.sqrt(x * x + y * y + z * z + w * w) - 1.0) > QUATERNION_TOLERANCE:
        return "imu_bad_quaternion"
    return yaw_of(x, y, z, w)
