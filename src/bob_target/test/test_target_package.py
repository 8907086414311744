"""bob_target as installed (`colcon test`): a target meeting a wall stops at it and turns back."""

import math

from bob_target.policy import TargetState, move


def test_a_target_is_clamped_to_the_wall_and_its_heading_reflected() -> None:
    state = TargetState(x=4.9, y=0.0, heading=0.0, vx=0.3, vy=0.0, wx=0.0, wy=0.0, timer=0, encounters=0,
                        escape_left=0)  # fmt: skip
    moved = move(state, arena=10.0)
    assert (moved.x, moved.y) == (5.0, 0.0) and math.cos(math.radians(moved.heading)) == -1.0  # back, west
    inside = move(TargetState(0.0, 0.0, 90.0, 0.0, 0.3, 0.0, 0.0, 0, 0, 0), arena=10.0)
    assert (inside.x, inside.y, inside.heading) == (0.0, 0.3, 90.0)
