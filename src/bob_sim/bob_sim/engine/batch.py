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
from bob_sim.scenario import Scenario
from bob_sim.scenario.sea import SensingParams
from bob_sim.world.kinematics import agent_bound
from bob_sim.world.placement import agent_start, target_start
from bob_target import policy

POLICY_CODES = {"evasive": kernels.EVASIVE, "waypoint": kernels.WAYPOINT, "flee": kernels.FLEE}


def kernel_params(scenario: Scenario) -> np.ndarray:
    """The scalar parameters of a scenario as the kernels' one-element parameter array."""
    world, agent, target = scenario.world, scenario.agent, scenario.targets
    record = np.zeros(1, kernels.PARAMS_DTYPE)
    values = {
        "arena": world.arena,
        "bound": agent_bound(world.arena, world.wall_margin),
        "rho": world.sensing_radius,
        "sequential": scenario.engine.update_order == "sequential",
        "t_mem": agent.t_mem,
        "omega": agent.omega,
        "c": agent.c,
        "r_min": agent.r_min,
        "r_max": agent.r_max,
        "dr_search": agent.dr_search,
        "dr_track": agent.dr_track,
        "exponent": agent.exponent,
        "eps": agent.eps,
        "normalise": agent.speed_rule == "normalise",
        "policy": POLICY_CODES[target.policy],
        "speed": target.speed,
        "t_limit": target.t_limit,
        "t_evade": target.t_evade,
        "d_tt": target.d_tt,
        "t_radius": target.repulsion_radius,
        "t_exponent": target.exponent,
        "t_eps": target.eps,
        "strict": target.counter == "strict",
        "free_waypoint": target.free_motion == "waypoint",
        "reach": target.waypoint_reach,
        "timeout": target.waypoint_timeout,
        "radio_range": -1.0 if scenario.radio.range is None else scenario.radio.range,
        "loss": scenario.radio.loss,
        "max_age": scenario.radio.max_age,
        "pose_sigma": scenario.sensing.pose_sigma,
        "p_detect": scenario.sensing.p_detect,
        "detect_sigma": scenario.sensing.detect_sigma,
        "adapt": agent.adapt != "none",
        "adapt_target": agent.adapt_target,
        "adapt_rate": agent.adapt_rate,
        "adapt_gain": agent.adapt_gain,
        "adapt_per_target": agent.adapt_per_target,
        "adapt_separation": agent.adapt_separation,
        "anchored": agent.adapt == "anchored",
        "adapt_k_ref": agent.adapt_k_ref,
        "adapt_k_fall": agent.adapt_k_fall,
        "adapt_band": agent.adapt_band,
        "k_max": scenario.agents - 1,
        "k_repulsion": agent.k_repulsion,
        "symmetric": agent.network == "symmetric",
    }
    for name, value in values.items():
        record[name] = value
    return record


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
        self.params = kernel_params(scenario)
        self.agents = np.zeros((self.replicas, n), kernels.AGENT_DTYPE)
        self.targets = np.zeros((self.replicas, j), kernels.TARGET_DTYPE)
        # Each agent's neighbour list, nearest first; it starts as any k_max others (kernels.nearest_neighbours).
        k_max = int(max(self.agent_k.max(), scenario.agent.k_repulsion))
        others = [[o for o in range(n) if o != i][:k_max] for i in range(n)]
        self.neighbours = np.tile(np.array(others, dtype=np.int64).reshape(n, k_max), (self.replicas, 1, 1))
        for r, key in enumerate(int(k) for k in self.keys):
            for i in range(n):
                x, y = agent_start(key, i, arena)
                state = strategy.initial_state(x, y, scenario.agent_params(i))
                self.agents[r, i] = (x, y, 0.0, 0.0, state.radius, False, False, 0, 0, 0, False, 0, 0, 0, state.kappa,
                                     state.engagement, state.in_sight)  # fmt: skip
            for m in range(j):
                stream = stream_id(StreamKind.TARGET, m)
                o = policy.initial_state(
                    *target_start(key, m, arena), arena, lambda d, s=stream, k=key: uniform(k, s, 0, d)
                )
                self.targets[r, m] = (o.x, o.y, o.heading, o.vx, o.vy, o.wx, o.wy, o.timer, o.encounters, 0)
        # At sea (docs/model.md section 9) or with an adaptive k: the held beacons and those in flight (engine.sea).
        self.at_sea = not scenario.radio.ideal or scenario.sensing != SensingParams() or scenario.agent.adapt != "none"
        # At sea through the sensors alone, every buoy hears all: the ideal step's neighbour search (sea.step_sensed).
        plain_radio = scenario.radio.ideal and scenario.agent.adapt == "none" and scenario.agent.k_repulsion == 0
        self.sensors_only = self.at_sea and plain_radio and not beacon_tables
        if self.at_sea and not self.sensors_only:
            self.held = np.zeros((self.replicas, sea.FIELDS, n, n))
            self.flight = np.zeros((self.replicas, scenario.radio.delay + 1, sea.FIELDS, n, n))
            self.held[:, sea.STEP] = self.flight[:, :, sea.STEP] = sea.NONE
        elif self.replicas == 1:
            self.work = kernels.make_work(n, j, k_max)  # its scratch (`kernels.advance` makes one per replica)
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
        if self.sensors_only:
            sea.advance_sensed(
                self.agents, self.targets, self.neighbours, self.agent_k, self.agent_vmax, self.params, self.keys,
                self.t, steps, self.window, self.win_covered, self.win_tracking,
            )  # fmt: skip
        elif self.at_sea:
            sea.advance(
                self.agents, self.targets, self.agent_k, self.agent_vmax, self.params, self.keys, self.held,
                self.flight, self.t, steps, self.window, self.win_covered, self.win_tracking,
            )  # fmt: skip
        elif self.replicas == 1:  # called directly, outside numba's parallel loop: 1.04-1.06x
            kernels.run_replica(
                self.agents[0], self.targets[0], self.neighbours[0], self.agent_k, self.agent_vmax, self.params[0],
                self.keys[0], self.t, steps, self.window, self.win_covered[0], self.win_tracking[0], self.work,
            )  # fmt: skip
        else:
            kernels.advance(
                self.agents, self.targets, self.neighbours, self.agent_k, self.agent_vmax, self.params, self.keys,
                self.t, steps, self.window, self.win_covered, self.win_tracking,
            )  # fmt: skip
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
        return [
            strategy.AgentState(
                float(a["x"]),
                float(a["y"]),
                float(a["vx"]),
                float(a["vy"]),
                bool(a["tracking"]),
                float(a["radius"]),
                strategy.Sighting(float(a["sx"]), float(a["sy"]), int(a["st"])) if a["has_sighting"] else None,
                strategy.Sighting(float(a["px"]), float(a["py"]), int(a["pt"])) if a["has_attraction"] else None,
                float(a["kappa"]),
                float(a["engagement"]),
                float(a["in_sight"]),
            )
            for a in self.agents[replica]
        ]

    def target_states(self, replica: int = 0) -> list[policy.TargetState]:
        """Replica `replica`'s targets in the pure model's form."""
        return [
            policy.TargetState(
                float(o["x"]),
                float(o["y"]),
                float(o["heading"]),
                float(o["vx"]),
                float(o["vy"]),
                float(o["wx"]),
                float(o["wy"]),
                int(o["timer"]),
                int(o["encounters"]),
                int(o["escape_left"]),
            )
            for o in self.targets[replica]
        ]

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
