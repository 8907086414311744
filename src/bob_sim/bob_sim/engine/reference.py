"""The plain reference engine: one replica stepped by the world, one Buoy per agent, one Target per target.

It is the readable statement of docs/model.md's step order, with the same pieces the fleet's nodes run
(bob_sim.world.step.World, bob_agent.buoy.Buoy, bob_target.target.Target), and the yardstick the
compiled batch engine is held equal to; it is far too slow for sweeps.
"""

from dataclasses import dataclass, replace

from bob_agent import strategy
from bob_agent.buoy import Buoy
from bob_interfaces.beacon import BeaconRow
from bob_interfaces.randomness import run_key
from bob_sim.scenario import Scenario
from bob_sim.world.step import AgentInputs, World
from bob_target import policy
from bob_target.target import Target


@dataclass(frozen=True)
class StepRecord:
    """What the metrics need of one step: coverage per target, recorded mode per agent."""

    covered: list[bool]
    tracking: list[bool]


class ReferenceWorld:
    """One replica of a scenario, stepped with the pure per-agent model."""

    def __init__(self, scenario: Scenario, replica: int = 0) -> None:
        self.scenario = scenario
        key = run_key(scenario.run.seed, replica)
        self.world = World(scenario, key)
        n, max_age = scenario.agents, scenario.radio.max_age
        self.buoys = [Buoy(i, scenario.agent_params(i), key, max_age, k_max=n - 1) for i in range(n)]
        self.bodies = [Target(m, scenario.targets, key, scenario.world.arena) for m in range(scenario.target_count)]
        self.t = 0

    @property
    def agents(self) -> list[strategy.AgentState]:
        """Each agent's state at the world's position (its initial state before the first step)."""
        return [
            strategy.initial_state(*p, buoy.params) if buoy.state is None else replace(buoy.state, x=p[0], y=p[1])
            for buoy, p in zip(self.buoys, self.world.agents, strict=True)
        ]

    @property
    def targets(self) -> list[policy.TargetState]:
        """Each target's state at the world's position."""
        return [
            body.initial(p) if body.state is None else replace(body.state, x=p[0], y=p[1])
            for body, p in zip(self.bodies, self.world.targets, strict=True)
        ]

    def set_agent(self, i: int, state: strategy.AgentState) -> None:
        """Put agent i in `state` (its position is the world's; for tests that arrange a world by hand)."""
        self.buoys[i].state = state
        self.world.agents[i] = (state.x, state.y)

    def set_target(self, m: int, state: policy.TargetState) -> None:
        """Put target m in `state` (its position is the world's)."""
        self.bodies[m].state = state
        self.world.targets[m] = (state.x, state.y)

    def step(self) -> StepRecord:
        """Advance one step (phases A-D of docs/model.md section 3)."""
        self.t += 1
        t, world = self.t, self.world
        # Phase A: coverage from the agents' start positions; each target's policy; targets move.
        covered = world.coverage()
        for m, seen in enumerate(world.target_inputs()):
            state = self.bodies[m].step(t, seen.pose, seen.contacts, seen.others)
            world.target_commands[m] = (state.vx, state.vy)
        world.move_targets()
        # Phase B: each agent records its mode, perceives the targets' new positions, expires memory.
        beacons = {i: self.perceive(i, t, seen) for i, seen in world.agent_inputs(t).items()}
        tracking = [row.tracking for row in beacons.values()]
        # Phases C and D: hear the beacons, decide, move.
        if self.scenario.engine.update_order == "synchronous":
            for i, rows in world.deliver(t, beacons).items():
                self.decide(i, rows)
            world.move_agents()
        else:  # agents in index order, each hearing the earlier ones' new positions and dropped sightings
            for i in range(len(self.buoys)):
                self.decide(i, [self.beacon_now(j, t) for j in range(len(self.buoys)) if j != i])
                world.move_agent(i)
        return StepRecord(covered, tracking)

    def perceive(self, i: int, t: int, seen: AgentInputs) -> BeaconRow:
        """Agent i perceives what its sensors give it at step t; its beacon."""
        return self.buoys[i].perceive(t, *seen.pose, seen.detections)

    def decide(self, i: int, rows: list[BeaconRow]) -> None:
        """Agent i hears `rows` and decides; the world takes its velocity."""
        self.buoys[i].hear(rows)
        state = self.buoys[i].decide()
        self.world.agent_commands[i] = (state.vx, state.vy)

    def beacon_now(self, j: int, t: int) -> BeaconRow:
        """Agent j's beacon as it stands at this moment of a sequential step: where the world has it, and
        its own sighting (dropped if it has just adopted a newer one)."""
        x, y = self.world.agents[j]
        return BeaconRow(j, t, x, y, self.buoys[j].state.sighting, False)
