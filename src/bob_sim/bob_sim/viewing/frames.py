"""Frames of a fleet, assembled from its snapshots: what a viewer draws at one step.

The world publishes /swarm/agents and /swarm/targets (stamped with the step) and /swarm/modes
(`[step, modes...]`) once per step; a frame is complete when all three of a step are in. Headings
follow each body's displacement between consecutive frames (kept while it stands still), and each
target keeps a short trail of its recent positions. Pure Python: the markers node, the live view
and the bag replay all feed the same assembler.
"""

from collections import deque
from dataclasses import dataclass

from bob_interfaces.geometry import Point, heading

PARTS = ("agents", "targets", "modes")


@dataclass(frozen=True)
class Frame:
    step: int
    agents: list[Point]
    targets: list[Point]
    modes: list[int]  # 0 search, 1 track, 255 dead (bob_interfaces.topics)
    agent_headings: list[float]  # radians, from the last displacement (0 before any)
    target_headings: list[float]
    trails: list[list[Point]]  # each target's recent positions, oldest first, the current one last

    def as_dict(self) -> dict[str, object]:
        """The JSON form the browser view receives (positions rounded to 1e-4 model units)."""

        def points(values: list[Point]) -> list[list[float]]:
            return [[round(x, 4), round(y, 4)] for x, y in values]

        return {
            "step": self.step,
            "agents": points(self.agents),
            "targets": points(self.targets),
            "modes": self.modes,
            "agent_headings": [round(h, 4) for h in self.agent_headings],
            "target_headings": [round(h, 4) for h in self.target_headings],
            "trails": [points(trail) for trail in self.trails],
        }


def headings(previous: list[Point], now: list[Point], held: list[float]) -> list[float]:
    """The direction of each body's move from `previous` to `now`; `held` where it did not move."""
    if len(previous) != len(now):
        return [0.0] * len(now)
    return [heading(p, q, h) for p, q, h in zip(previous, now, held, strict=True)]


class FrameAssembler:
    """Collects the three snapshots of each step; `add` returns the frame a part completes.

    Frames come out in step order: a part of a step at or before the newest frame is dropped, and so
    are the unfinished parts of earlier steps once a later one completes (a viewer that joined late,
    or a lost message, never stalls it)."""

    def __init__(self, trail: int = 20) -> None:
        self.parts: dict[int, dict[str, list]] = {}
        self.last: Frame | None = None
        self.trail_length = trail
        self.trails: list[deque[Point]] = []

    def add(self, part: str, step: int, values: list) -> Frame | None:
        if part not in PARTS:
            raise ValueError(f"unknown part {part!r}: one of {', '.join(PARTS)}")
        if self.last is not None and step <= self.last.step:
            return None
        got = self.parts.setdefault(step, {})
        got[part] = values
        if len(got) < len(PARTS):
            return None
        for old in [s for s in self.parts if s <= step]:
            del self.parts[old]
        return self._frame(step, got)

    def _frame(self, step: int, got: dict[str, list]) -> Frame:
        agents, targets = list(got["agents"]), list(got["targets"])
        last = self.last
        if last is None or len(self.trails) != len(targets):
            self.trails = [deque(maxlen=self.trail_length) for _ in targets]
        for trail, point in zip(self.trails, targets, strict=True):
            trail.append(point)
        frame = Frame(
            step=step,
            agents=agents,
            targets=targets,
            modes=[int(m) for m in got["modes"]],
            agent_headings=headings(last.agents, agents, last.agent_headings) if last else [0.0] * len(agents),
            target_headings=headings(last.targets, targets, last.target_headings) if last else [0.0] * len(targets),
            trails=[list(trail) for trail in self.trails],
        )
        self.last = frame
        return frame
