"""The world's part of a step, which both drivers (bob_sim.ros.world_node.lockstep, .realtime) call in their
order: start a step (readmit rejoining buoys, publish the clock, snapshots and targets' inputs), move the
targets and publish the buoys' inputs, relay the beacons (the link layer), move the buoys and end the step.
It keeps the answers that arrived (beacons, commands, modes) and where the time goes (StepCost)."""

import time
from array import array

from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.ros import messages
from bob_interfaces.steps import StepClock
from bob_sim.ros.world_node.barrier import Barrier, Group
from bob_sim.ros.world_node.endpoints import WorldEndpoints
from bob_sim.ros.world_node.record import StepCost, WorldRecord
from bob_sim.world.step import World


class Stepping:
    def __init__(
        self, world: World, barrier: Barrier, record: WorldRecord, endpoints: WorldEndpoints, clock: StepClock, log
    ) -> None:  # fmt: skip
        """`log`: the node's logger (dead and rejoined nodes reach /rosout)."""
        self.world, self.barrier, self.record, self.endpoints, self.clock, self.log = (
            world, barrier, record, endpoints, clock, log
        )  # fmt: skip
        self.t = 0
        self.beacons: dict[int, array] = {}
        self.modes = [topics.SEARCH] * len(world.live)
        self.cost = StepCost()

    # ---- answers ----

    def take_beacon(self, i: int, row: BeaconRow) -> None:
        self.beacons[i] = array("d", beacon_values(row))
        self.modes[i] = topics.TRACK if row.tracking else topics.SEARCH

    def take_command(self, group: Group, index: int, vx: float, vy: float) -> None:
        commands = self.world.target_commands if group is Group.TARGETS else self.world.agent_commands
        commands[index] = (vx, vy)

    # ---- the step's parts ----

    def start_step(self) -> None:
        """Step t + 1: the buoys that said hello again rejoin; the clock, snapshots and targets' inputs go out."""
        self.t += 1
        now = time.monotonic()
        for i in self.barrier.readmit(now):
            self.world.live[i] = True
            self.beacons.pop(i, None)
            name = self.barrier.agents[i].name
            self.record.came_back(name, self.t)
            self.log.info(f"{name} rejoined at step {self.t}")
        if self.t == 1:
            self.record.first_step_at = now
        live_targets = [member.alive for member in self.barrier.targets]
        self.endpoints.publish_step(messages.step_stamp(self.clock, self.t), self.world, live_targets)

    def move_targets(self) -> None:
        self.world.move_targets()

    def publish_agent_inputs(self) -> None:
        self.endpoints.publish_agent_inputs(messages.step_stamp(self.clock, self.t), self.world, self.t)

    def relay_beacons(self) -> None:
        """The link layer: each live buoy's inbox (the other live buoys' latest beacons as the link delivers
        them), and the fleet's modes."""
        modes = [mode if alive else topics.DEAD for mode, alive in zip(self.modes, self.world.live, strict=True)]
        self.endpoints.publish_link_layer(self.t, modes, self.world.deliver(self.t, self.beacons))

    def move_agents(self) -> None:
        self.world.move_agents()
        self.record.step_ended(self.t, self.world.agents + self.world.targets, time.monotonic())

    def declare_dead(self, dead: list[tuple[Group, int]]) -> None:
        for group, index in dead:
            if group is Group.AGENTS:
                self.world.live[index] = False
            name = self.barrier.groups[group][index].name
            self.record.died(name, self.t)
            self.log.warning(f"{name} declared dead at step {self.t}: silent for more than {self.barrier.timeout:g} s")
