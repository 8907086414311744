"""The agents' and targets' move (docs/model.md phases A and D): integrate the commanded velocity, clamp."""

from bob_interfaces.geometry import Point


def agent_bound(arena: float, wall_margin: float) -> float:
    """Agents' coordinates stay within [-bound, bound]."""
    return arena / 2.0 - wall_margin


def clamp(value: float, bound: float) -> float:
    return min(max(value, -bound), bound)


def moved(position: Point, velocity: Point, bound: float) -> Point:
    """x += v, each coordinate clamped to [-bound, bound] (the velocity itself is not changed)."""
    return clamp(position[0] + velocity[0], bound), clamp(position[1] + velocity[1], bound)
