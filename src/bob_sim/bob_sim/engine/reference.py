"""The plain reference engine: steps one replica by calling the per-agent and per-target models.

It is the readable statement of MODEL.md's step order and the yardstick the compiled batch engine is
held equal to; it is far too slow for sweeps.
"""

from dataclasses import dataclass

from bob_agent import strategy
from bob_agent.strategy import AgentState
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_sim.scenario import Scenario
from bob_sim.world.kinematics import agent_bound, move_agent
from bob_sim.world.placement import agent_start, target_start
from bob_sim.world.sensing import contacts, detections
from bob_target import policy
from bob_target.policy import TargetState


@dataclass(frozen=True)
class StepRecord:
    """What the metrics need of one step: coverage per target, recorded mode per agent."""

    covered: list[bool]
    tracking: list[bool]


class ReferenceWorld:
    """One replica of a scenario, stepped with the pure per-agent model."""

    def __init__(self, scenario: Scenario, replica: int = 0) -> None:
        self.scenario = scenario
        self.key = run_key(scenario.run.seed, replica)
        self.t = 0
        arena = scenario.world.arena
        self.params = [scenario.agent_params(i) for i in range(scenario.agents)]
        self.agents: list[AgentState] = [
            strategy.initial_state(*agent_start(self.key, i, arena), p) for i, p in enumerate(self.params)
        ]
        self.targets: list[TargetState] = [
            policy.initial_state(*target_start(self.key, m, arena), arena, self.target_draw(m, 0))
            for m in range(scenario.target_count)
        ]

    def target_draw(self, m: int, t: int):
        stream = stream_id(StreamKind.TARGET, m)
        return lambda draw: uniform(self.key, stream, t, draw)

    def agent_draw(self, i: int, t: int):
        stream = stream_id(StreamKind.AGENT, i)
        return lambda: uniform(self.key, stream, t, 0)

    def step(self) -> StepRecord:
        """Advance one step (phases A-D of MODEL.md section 3)."""
        self.t += 1
        t, sc = self.t, self.scenario
        rho, arena = sc.world.sensing_radius, sc.world.arena
        positions = [(a.x, a.y) for a in self.agents]
        starts = [(o.x, o.y) for o in self.targets]
        # Phase A: coverage from the agents' start positions, then each target's policy.
        touching = [[positions[i] for i in contacts(p, positions, rho)] for p in starts]
        covered = [bool(c) for c in touching]
        self.targets = [
            policy.step(o, touching[m], starts[:m] + starts[m + 1 :], sc.targets, arena, self.target_draw(m, t))
            for m, o in enumerate(self.targets)
        ]
        # Phase B: record modes, perceive the targets' new positions, expire memory.
        tracking = [a.tracking for a in self.agents]
        seen = [(o.x, o.y) for o in self.targets]
        self.agents = [
            strategy.perceive(a, detections(positions[i], seen, rho), t, self.params[i])
            for i, a in enumerate(self.agents)
        ]
        # Phases C and D.
        if sc.engine.update_order == "synchronous":
            beacons = [strategy.beacon_of(i, a) for i, a in enumerate(self.agents)]
            self.agents = [self.decide_and_move(i, beacons, t) for i in range(len(self.agents))]
        else:
            for i in range(len(self.agents)):
                beacons = [strategy.beacon_of(j, a) for j, a in enumerate(self.agents)]
                self.agents[i] = self.decide_and_move(i, beacons, t)
        return StepRecord(covered, tracking)

    def decide_and_move(self, i: int, beacons: list[strategy.Beacon], t: int) -> AgentState:
        params, agent = self.params[i], self.agents[i]
        others = beacons[:i] + beacons[i + 1 :]
        neighbours = strategy.nearest_neighbours(agent, others, params.k)
        decided = strategy.decide(agent, neighbours, params, self.agent_draw(i, t))
        world = self.scenario.world
        return move_agent(decided, agent_bound(world.arena, world.wall_margin))
