"""The batch simulator: many replicas of a scenario stepped by the compiled kernels.

Initial states come from the same placement and target initialisation as the reference engine, and
the kernels mirror the pure model, so replica r equals `ReferenceWorld(scenario, replica=r)`.
"""

from collections.abc import Callable

import numpy as np

from bob_agent import strategy
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_metrics.metrics import theta, xi
from bob_sim.engine import kernels, sea
from bob_sim.engine.layout import AGENTS, TARGETS, params_record
from bob_sim.scenario import Scenario
from bob_sim.scenario.sea import SensingParams
from bob_sim.world.placement import agent_start, target_start
from bob_target import policy


class BatchSimulation:
    """All replicas of one scenario, advanced together; metrics kept as windowed counts."""

    def __init__(
        self, scenario: Scenario, replicas: int | None = None, first_replica: int = 0, beacon_tables: bool = False
    ) -> None:
        """Replicas first_replica .. first_replica + replicas - 1 of the scenario (default: all of run.replicas);
        `beacon_tables` steps a sea of the sensors alone through the general step (the same numbers, slower:
        for comparisons)."""
        self.scenario = scenario
        self.replicas = scenario.run.replicas if replicas is None else replicas
        n, j, arena = scenario.agents, scenario.target_count, scenario.world.arena
        numbers = range(first_replica, first_replica + self.replicas)
        self.keys = np.array([run_key(scenario.run.seed, r) for r in numbers], dtype=np.uint64)
        self.agent_k = np.array([scenario.agent_params(i).k for i in range(n)], dtype=np.int64)
        self.agent_vmax = np.array([scenario.agent_params(i).v_max for i in range(n)], dtype=np.float64)
        self.params = params_record(scenario)
        self.agents = np.zeros((self.replicas, n), AGENTS.dtype)
        self.targets = np.zeros((self.replicas, j), TARGETS.dtype)
        # Each agent's neighbour list, nearest first; it starts as any k_max others (kernels.nearest_neighbours).
        k_max = int(max(self.agent_k.max(), scenario.agent.k_repulsion))
        others = [[o for o in range(n) if o != i][:k_max] for i in range(n)]
        self.neighbours = np.tile(np.array(others, dtype=np.int64).reshape(n, k_max), (self.replicas, 1, 1))
        for r, key in enumerate(int(k) for k in self.keys):
            for i in range(n):
                x, y = agent_start(key, i, arena)
                self.agents[r, i] = AGENTS.pack(strategy.initial_state(x, y, scenario.agent_params(i)))
            for m in range(j):
                stream = stream_id(StreamKind.TARGET, m)
                o = policy.initial_state(
                    *target_start(key, m, arena), arena, lambda d, s=stream, k=key: uniform(k, s, 0, d)
                )
                self.targets[r, m] = TARGETS.pack(o)
        # The compiled loop this sea needs (docs/model.md section 9) and the arrays it advances: the ideal step; a
        # sea of the sensors alone, where every buoy hears all, so the ideal step's neighbour search serves
        # (sea.step_sensed); any other sea or an adaptive k, with the beacons held and those in flight.
        agent = scenario.agent
        self.at_sea = not scenario.radio.ideal or scenario.sensing != SensingParams() or agent.adapt != "none"
        plain_radio = scenario.radio.ideal and agent.adapt == "none" and agent.k_repulsion == 0
        self.sensors_only = self.at_sea and plain_radio and not beacon_tables
        ideal = (self.agents, self.targets, self.neighbours, self.agent_k, self.agent_vmax, self.params, self.keys)
        if not self.at_sea:
            self.kernel, self.arrays = kernels.advance, ideal
        elif self.sensors_only:
            self.kernel, self.arrays = sea.advance_sensed, ideal
        else:
            held = np.zeros((self.replicas, sea.FIELDS, n, n))
            flight = np.zeros((self.replicas, scenario.radio.delay + 1, sea.FIELDS, n, n))
            held[:, sea.STEP] = flight[:, :, sea.STEP] = sea.NONE
            self.kernel = sea.advance
            self.arrays = (self.agents, self.targets, self.agent_k, self.agent_vmax, self.params, self.keys)
            self.arrays += (held, flight)
        self.t = 0
        self.window = scenario.run.window
        self.win_covered = np.zeros((self.replicas, 0), np.int64)
        self.win_tracking = np.zeros((self.replicas, 0), np.int64)

    def _ensure_windows(self, steps: int) -> None:
        """Make the window series long enough for a run of `steps` steps."""
        missing = -(-steps // self.window) - self.win_covered.shape[1]
        if missing > 0:
            self.win_covered = np.pad(self.win_covered, ((0, 0), (0, missing)))
            self.win_tracking = np.pad(self.win_tracking, ((0, 0), (0, missing)))

    def advance(self, steps: int) -> None:
        """Run `steps` more steps of every replica."""
        self._ensure_windows(self.t + steps)
        self.kernel(*self.arrays, self.t, steps, self.window, self.win_covered, self.win_tracking)
        self.t += steps

    def run(self, steps: int, chunk: int = 0, progress: Callable[[int], None] | None = None) -> None:
        """Run `steps` steps, in chunks of `chunk` (0: all at once) reporting to `progress(done)`."""
        chunk = chunk or steps
        done = 0
        while done < steps:
            part = min(chunk, steps - done)
            self.advance(part)
            done += part
            if progress:
                progress(part)

    def agent_states(self, replica: int = 0) -> list[strategy.AgentState]:
        """Replica `replica`'s agents in the pure model's form (for comparison and drawing)."""
        return [AGENTS.unpack(a) for a in self.agents[replica]]

    def target_states(self, replica: int = 0) -> list[policy.TargetState]:
        """Replica `replica`'s targets in the pure model's form."""
        return [TARGETS.unpack(o) for o in self.targets[replica]]

    def xi_per_replica(self) -> list[float]:
        covered = self.win_covered.sum(axis=1)
        return [xi(int(c), self.t, self.scenario.target_count) for c in covered]

    def theta_per_replica(self) -> list[float]:
        tracking = self.win_tracking.sum(axis=1)
        return [theta(int(s), self.t, self.scenario.agents) for s in tracking]

    def series(self) -> dict[str, list]:
        """Per-window Xi and Theta of each replica (the last window may be partial)."""
        windows = -(-self.t // self.window)
        steps = [min(self.window, self.t - w * self.window) for w in range(windows)]
        j, n = self.scenario.target_count, self.scenario.agents
        covered, tracking = self.win_covered[:, :windows], self.win_tracking[:, :windows]
        return {
            "step": [min((w + 1) * self.window, self.t) for w in range(windows)],
            "xi": [[xi(int(c), s, j) for c, s in zip(row, steps, strict=True)] for row in covered],
            "theta": [[theta(int(c), s, n) for c, s in zip(row, steps, strict=True)] for row in tracking],
        }
