"""Initial placement of agents and targets from the run's counter-based random streams."""

from bob_interfaces.randomness import StreamKind, stream_id, uniform
from bob_target.policy import uniform_point


def agent_start(key: int, index: int, arena: float) -> tuple[float, float]:
    """Agent `index`'s initial position, uniform in the arena."""
    stream = stream_id(StreamKind.AGENT_PLACEMENT, index)
    return uniform_point(uniform(key, stream, 0, 0), uniform(key, stream, 0, 1), arena)


def target_start(key: int, index: int, arena: float) -> tuple[float, float]:
    """Target `index`'s initial position, uniform in the arena."""
    stream = stream_id(StreamKind.TARGET_PLACEMENT, index)
    return uniform_point(uniform(key, stream, 0, 0), uniform(key, stream, 0, 1), arena)
