"""Who is within the sensing radius of whom: targets' contacts and agents' detections."""

from collections.abc import Sequence

Point = tuple[float, float]


def within(a: Point, b: Point, radius: float) -> bool:
    """|a - b| <= radius, compared in squares."""
    dx = a[0] - b[0]
    dy = a[1] - b[1]
    return dx * dx + dy * dy <= radius * radius


def contacts(target: Point, agents: Sequence[Point], radius: float) -> list[int]:
    """Indices of the agents within `radius` of the target, in index order."""
    return [i for i, agent in enumerate(agents) if within(target, agent, radius)]


def detections(agent: Point, targets: Sequence[Point], radius: float) -> list[Point]:
    """Positions of the targets within `radius` of the agent, in target index order."""
    return [target for target in targets if within(agent, target, radius)]
