"""One target over time, from plain values: each step its pose and what it senses in, its velocity out.

The reference engine runs one Target per target and the target node wraps one, so both step the
policy (bob_target.policy) the same way: the state is initialised at the first pose (waypoint and
heading from the target's step-0 draws) and takes the world's position at every step.
"""

from collections.abc import Sequence
from dataclasses import replace

from bob_interfaces.randomness import StreamKind, stream_id, uniform
from bob_target import policy
from bob_target.params import TargetParams

Point = tuple[float, float]


class Target:
    """Target `target_id`'s policy state and random stream in an arena of side `arena`."""

    def __init__(self, target_id: int, params: TargetParams, key: int, arena: float) -> None:
        self.params, self.key, self.arena = params, key, arena
        self.stream = stream_id(StreamKind.TARGET, target_id)
        self.state: policy.TargetState | None = None

    def draws(self, step: int) -> policy.Draw:
        return lambda draw: uniform(self.key, self.stream, step, draw)

    def initial(self, pose: Point) -> policy.TargetState:
        return policy.initial_state(*pose, self.arena, self.draws(0))

    def step(self, step: int, pose: Point, contacts: Sequence[Point], others: Sequence[Point]) -> policy.TargetState:
        """The policy's step from `pose` (the world's position); the new state, whose (vx, vy) is the command."""
        start = self.initial(pose) if self.state is None else replace(self.state, x=pose[0], y=pose[1])
        self.state = policy.step(start, contacts, others, self.params, self.arena, self.draws(step))
        return self.state
