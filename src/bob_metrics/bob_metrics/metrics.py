"""Tracking performance Xi and engagement ratio Theta (docs/model.md section 5), with windowed series."""

from collections.abc import Sequence
from dataclasses import dataclass, field

from bob_interfaces.geometry import Point, within


def coverage(agents: Sequence[Point], targets: Sequence[Point], radius: float) -> list[bool]:
    """Per target: is at least one agent within `radius` of it (docs/model.md section 1)."""
    return [any(within(target, agent, radius) for agent in agents) for target in targets]


def xi(covered: int, steps: int, targets: int) -> float:
    """Xi = (covered target-steps) / (T * J); 0 for an empty run."""
    return covered / (steps * targets) if steps and targets else 0.0


def theta(tracking: int, steps: int, agents: int) -> float:
    """Theta = (tracking agent-steps) / (T * N); 0 for an empty run."""
    return tracking / (steps * agents) if steps and agents else 0.0


@dataclass
class Window:
    """Counts over a run of consecutive steps."""

    steps: int = 0
    covered: int = 0
    tracking: int = 0
    agent_steps: int = 0


@dataclass
class TrackingMetrics:
    """Accumulates Xi and Theta step by step, with a series over windows of `window` steps.

    `agents` may shrink during a run (a dead buoy stops counting); Theta divides by the agent-steps
    actually recorded, which is N * T when every agent lives throughout.
    """

    targets: int
    window: int = 1000
    total: Window = field(default_factory=Window)
    windows: list[Window] = field(default_factory=list)

    def record(self, covered: Sequence[bool], tracking: Sequence[bool]) -> None:
        """Add one step: coverage of each target, and the recorded mode of each live agent."""
        if not self.windows or self.windows[-1].steps == self.window:
            self.windows.append(Window())
        for bucket in (self.total, self.windows[-1]):
            bucket.steps += 1
            bucket.covered += sum(bool(c) for c in covered)
            bucket.tracking += sum(bool(s) for s in tracking)
            bucket.agent_steps += len(tracking)

    @property
    def xi(self) -> float:
        return xi(self.total.covered, self.total.steps, self.targets)

    @property
    def theta(self) -> float:
        return theta(self.total.tracking, self.total.agent_steps, 1)

    def series(self) -> dict[str, list[float]]:
        """Xi and Theta per window, with each window's last step."""
        ends, xis, thetas = [], [], []
        done = 0
        for w in self.windows:
            done += w.steps
            ends.append(done)
            xis.append(xi(w.covered, w.steps, self.targets))
            thetas.append(theta(w.tracking, w.agent_steps, 1))
        return {"step": ends, "xi": xis, "theta": thetas}
