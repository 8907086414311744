"""What a stamped input says, checked: its frame, its numbers and its step (plain values in, model values
out). A bad input raises MessageError naming the reason; nodes drop it and count the reason.

The ROS side (bob_interfaces.ros.messages) takes the stamp, frame and numbers out of a message and calls
these, so a node and a simulation process that hands its buoys plain values apply the same checks.
"""

import math
from collections.abc import Sequence

from bob_interfaces.beacon import MessageError
from bob_interfaces.steps import StepClock
from bob_interfaces.topics import FRAME

Point = tuple[float, float]


def check_frame(frame: str) -> None:
    if frame != FRAME:
        raise MessageError("wrong_frame")


def check_finite(*values: float) -> None:
    if not all(math.isfinite(v) for v in values):
        raise MessageError("non_finite")


def step_of(ns: int, clock: StepClock, exact: bool) -> int:
    """The step of a stamp: on a step boundary (`exact`), or the step it falls in."""
    return clock.step_of(ns) if exact else clock.step_within(ns)


def position(
    ns: int, frame: str, x: float, y: float, clock: StepClock, scale: float = 1.0, exact: bool = True
) -> tuple[int, float, float]:
    """(step, x, y) in model units (positions divided by metres per unit)."""
    check_frame(frame)
    check_finite(x, y)
    return step_of(ns, clock, exact), x / scale, y / scale


def positions(
    ns: int, frame: str, points: Sequence[Point], clock: StepClock, scale: float = 1.0, exact: bool = True
) -> tuple[int, list[Point]]:
    """(step, points) in model units."""
    check_frame(frame)
    for x, y in points:
        check_finite(x, y)
    return step_of(ns, clock, exact), [(x / scale, y / scale) for x, y in points]


def velocity(ns: int, frame: str, vx: float, vy: float, clock: StepClock) -> tuple[int, float, float]:
    """(step, vx, vy) of a command stamped on a step boundary."""
    check_frame(frame)
    check_finite(vx, vy)
    return clock.step_of(ns), vx, vy


def modes(data: Sequence[int]) -> tuple[int, list[int]]:
    """/swarm/modes' data: (step, the mode of each buoy)."""
    if len(data) < 1:
        raise MessageError("bad_shape")
    return int(data[0]), [int(m) for m in data[1:]]
