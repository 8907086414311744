"""The world's side of one step (docs/model.md section 3), written once for the reference engine and the
world node.

The world holds the true positions of agents and targets, their headings (the direction of their last
move, 0 before any: the orientation of the pose topics), the velocity each was last commanded, and
which agents take part (a fleet's dead buoys neither sense, are sensed, nor move; a dead target's
node is gone but its body stays, still). In step order:
- phase A: `coverage` of the step, and each target's inputs (`target_inputs`: the agents in contact
  and the other targets, from positions at the start of the step); then `move_targets`;
- phase B: each agent's inputs (`agent_inputs`: its pose and the targets within rho of it, as its
  sensors perceive them: bob_sim.world.sensing);
- phase C: the beacons each agent hears (`deliver`, the radio: bob_sim.world.link);
- phase D: `move_agents` (or `move_agent` one at a time, for the sequential update order).
Moving applies the commanded velocity and clamps each coordinate: agents to the wall margin, targets
to the arena. The stored command is not changed by the clamp.
"""

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TypeVar

from bob_interfaces.geometry import Point, heading
from bob_metrics.metrics import coverage
from bob_sim.scenario import Scenario
from bob_sim.world.kinematics import agent_bound, moved
from bob_sim.world.link import LinkLayer
from bob_sim.world.placement import agent_start, target_start
from bob_sim.world.sensing import Sensors, contacts

Row = TypeVar("Row")


@dataclass(frozen=True)
class TargetInputs:
    """What a target knows at the start of a step."""

    pose: Point
    contacts: list[Point]  # agents within rho, in index order
    others: list[Point]  # the other targets, in index order


@dataclass(frozen=True)
class AgentInputs:
    """What an agent's sensors give it in phase B."""

    pose: Point
    detections: list[Point]  # targets within rho, in index order


class World:
    """True positions, commands and participation of one replica's agents and targets."""

    def __init__(self, scenario: Scenario, key: int) -> None:
        world = scenario.world
        self.rho, self.half = world.sensing_radius, world.arena / 2.0
        self.bound = agent_bound(world.arena, world.wall_margin)
        self.agents = [agent_start(key, i, world.arena) for i in range(scenario.agents)]
        self.targets = [target_start(key, m, world.arena) for m in range(scenario.target_count)]
        self.agent_headings = [0.0] * scenario.agents
        self.target_headings = [0.0] * scenario.target_count
        self.agent_commands: list[Point] = [(0.0, 0.0)] * scenario.agents
        self.target_commands: list[Point] = [(0.0, 0.0)] * scenario.target_count
        self.live = [True] * scenario.agents  # agents taking part
        self.link = LinkLayer(scenario.agents, key, scenario.radio)
        self.sensors = Sensors(scenario.sensing, key, self.rho)

    def live_agents(self) -> list[int]:
        return [i for i, alive in enumerate(self.live) if alive]

    # ---- phase A ----

    def coverage(self) -> list[bool]:
        """Per target: is a live agent within rho of it (positions at the start of the step)."""
        return coverage([self.agents[i] for i in self.live_agents()], self.targets, self.rho)

    def target_inputs(self) -> list[TargetInputs]:
        """Each target's pose, contacts and the other targets, at the start of the step."""
        live = [self.agents[i] for i in self.live_agents()]
        return [
            TargetInputs(
                pose,
                [live[i] for i in contacts(pose, live, self.rho)],
                self.targets[:m] + self.targets[m + 1 :],
            )
            for m, pose in enumerate(self.targets)
        ]

    def move_targets(self) -> None:
        before = self.targets
        self.targets = [moved(p, v, self.half) for p, v in zip(before, self.target_commands, strict=True)]
        moves = zip(before, self.targets, self.target_headings, strict=True)
        self.target_headings = [heading(p, q, h) for p, q, h in moves]

    # ---- phases B and C ----

    def agent_inputs(self, step: int) -> dict[int, AgentInputs]:
        """Each live agent's perceived pose and detections (of the targets' new positions) at `step`."""
        sense = self.sensors
        return {
            i: AgentInputs(sense.pose(i, step, self.agents[i]), sense.detections(i, step, self.agents[i], self.targets))
            for i in self.live_agents()
        }

    def deliver(self, step: int, beacons: Mapping[int, Row]) -> dict[int, list[Row]]:
        """The beacons of `step` (sender -> row) each live agent hears; only live senders are heard, and
        the radio's range is measured between true positions at the start of the step."""
        sent = {j: row for j, row in beacons.items() if self.live[j]}
        return self.link.deliver(step, sent, self.live_agents(), self.agents)

    # ---- phase D ----

    def move_agent(self, i: int) -> None:
        if self.live[i]:
            before, self.agents[i] = self.agents[i], moved(self.agents[i], self.agent_commands[i], self.bound)
            self.agent_headings[i] = heading(before, self.agents[i], self.agent_headings[i])

    def move_agents(self) -> None:
        for i in range(len(self.agents)):
            self.move_agent(i)
