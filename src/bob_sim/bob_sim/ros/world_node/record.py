"""What the world reports about a fleet run: progress events, deaths and rejoins, rejected inputs,
realtime lateness and (optionally) the trajectory; `world.json` and `trajectory.npz` at the end."""

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from bob_interfaces.assembly import Rejections
from bob_interfaces.events import Event, emit


class WorldRecord:
    def __init__(self, out_dir: Path | None, trajectory: bool, progress_every: float, now: float) -> None:
        self.out_dir, self.progress_every = out_dir, progress_every
        self.trajectory: list[np.ndarray] | None = [] if trajectory else None
        self.started, self.first_step_at, self.last_progress = now, 0.0, 0.0
        self.dead: list[dict] = []
        self.rejoined: list[dict] = []
        self.rejected = Rejections()
        self.lateness: list[float] = []  # realtime: how late each tick fired (s)

    def step_ended(self, step: int, positions: list[tuple[float, float]], now: float) -> None:
        """Keep the step's positions (agents then targets) if asked, and report progress now and then."""
        if self.trajectory is not None:
            self.trajectory.append(np.array(positions))
        if now - self.last_progress >= self.progress_every:
            self.last_progress = now
            emit(Event.PROGRESS, step=step, steps_per_second=self.steps_per_second(step, now))

    def steps_per_second(self, step: int, now: float) -> float:
        elapsed = now - self.first_step_at if self.first_step_at else 0.0
        return step / elapsed if elapsed > 0 else 0.0

    def died(self, node: str, step: int) -> None:
        self.dead.append({"node": node, "step": step, "monotonic_s": time.monotonic()})
        emit(Event.DEAD, node=node, step=step)

    def came_back(self, node: str, step: int) -> None:
        """A dead node readmitted (at `monotonic_s`, this host's CLOCK_MONOTONIC: comparable between processes)."""
        self.rejoined.append({"node": node, "step": step, "monotonic_s": time.monotonic()})
        emit(Event.REJOINED, node=node, step=step)

    def summary(self, ok: bool, mode: str, step: int, now: float, **extra: object) -> dict:
        record = {
            "ok": ok,
            "mode": mode,
            "steps": step,
            "steps_per_second": self.steps_per_second(step, now),
            "startup_s": (self.first_step_at or now) - self.started,
            "dead_nodes": self.dead,
            "rejoined_nodes": self.rejoined,
            "rejected": self.rejected,
            **extra,
        }
        if self.lateness:
            record["max_lateness_s"] = max(self.lateness)
            record["mean_lateness_s"] = sum(self.lateness) / len(self.lateness)
            record["p95_lateness_s"] = float(np.percentile(self.lateness, 95))
        return record

    def write(self, summary: dict) -> None:
        """world.json (and trajectory.npz) into the run directory, then the `done` event."""
        if self.out_dir:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            (self.out_dir / "world.json").write_text(json.dumps(summary, indent=2) + "\n")
            if self.trajectory:
                np.savez_compressed(self.out_dir / "trajectory.npz", positions=np.stack(self.trajectory))
        emit(Event.DONE, **summary)


class StepCost:
    """Where the world's wall time goes: its own work ("world": moving, sensing, publishing the step's
    inputs), the link layer ("link": delivering and publishing the inboxes), and the rest ("wait": in
    lockstep idle until the nodes' answers arrive, i.e. the agents' and targets' work and the transport;
    in realtime idle until the next tick)."""

    def __init__(self) -> None:
        self.seconds = {"world": 0.0, "link": 0.0}

    @contextmanager
    def timed(self, part: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[part] += time.perf_counter() - start

    def per_step(self, steps: int, wall: float) -> dict[str, float]:
        """Milliseconds per step of each part, over `steps` steps that took `wall` seconds."""
        if steps <= 0:
            return {}
        busy = {part: 1000 * s / steps for part, s in self.seconds.items()}
        return {**busy, "wait": max(0.0, 1000 * wall / steps - sum(busy.values()))}
