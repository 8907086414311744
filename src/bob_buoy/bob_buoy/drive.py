"""The drive bridge's core: a map-frame velocity (east, north, m/s) -> a body-frame command for a
differential-thrust drive: a forward speed (m/s) and a yaw rate (rad/s, counter-clockwise).

The course of the velocity is turned to within `turn_time_s` (yaw rate = heading error / turn_time_s,
at most `max_yaw_rate`), at the velocity's speed (at most `max_speed`). A course more than
`max_course_error` off the heading is turned to in place (forward speed 0). So a drive that turns to
its yaw rate for `turn_time_s` and then runs at the forward speed moves by exactly the map velocity
when no limit bites (the simulated drive does that, once a step)."""

import math
from dataclasses import dataclass

from bob_buoy.frames import wrap
from bob_interfaces.params import Param, check_fields, param

STAMPED = Param(False, "publish a TwistStamped in base_link with the command's stamp instead of a Twist")


@dataclass(frozen=True)
class DriveRules:
    max_speed: float = param(2.0, "largest forward speed commanded", unit="m/s", low=0.0, low_open=True)
    max_yaw_rate: float = param(0.5, "largest yaw rate commanded", unit="rad/s", low=0.0, low_open=True)
    turn_time_s: float = param(1.0, "a heading error is commanded away within this time (yaw rate = error / "
                               "turn_time_s, within max_yaw_rate)", unit="s", low=0.0, low_open=True)  # fmt: skip
    max_course_error: float = param(math.pi, "a course farther than this from the heading is turned to in place "
                                    "(forward speed 0; pi: never)", unit="rad", low=0.0, high=math.pi)  # fmt: skip
    max_heading_age_s: float = param(1.0, "a heading older than this is no heading: the command is zero",
                                     unit="s", low=0.0, low_open=True)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)


def body_command(rules: DriveRules, vx: float, vy: float, yaw: float) -> tuple[float, float]:
    """(forward m/s, yaw rate rad/s) for the map velocity (vx, vy) at heading `yaw`."""
    speed = math.hypot(vx, vy)
    if speed == 0.0:
        return 0.0, 0.0
    error = wrap(math.atan2(vy, vx) - yaw)
    yaw_rate = max(-rules.max_yaw_rate, min(rules.max_yaw_rate, error / rules.turn_time_s))
    forward = min(speed, rules.max_speed) if abs(error) <= rules.max_course_error else 0.0
    return forward, yaw_rate
