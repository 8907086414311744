"""The lockstep driver: a step has three rounds (the targets answer with their commands, the buoys with
their beacons, the buoys with their commands) and the world moves on when every live node has answered;
a node silent for `timeout` seconds is dead (bob_sim.ros.world_node.barrier). So a lockstep fleet equals
the batch engine, bit for bit, however slow its nodes."""

import time
from collections.abc import Callable

from bob_sim.ros.world_node.barrier import Barrier, Group, Phase
from bob_sim.ros.world_node.stepping import Stepping


class Lockstep:
    def __init__(self, stepping: Stepping, barrier: Barrier, steps: int, finish: Callable[[], None]) -> None:
        self.stepping, self.barrier, self.steps, self.finish = stepping, barrier, steps, finish

    def begin(self, now: float, _every: object = None) -> None:
        """Every node is ready: step 1 starts."""
        self.start_step(now)

    def accepted(self, group: Group, phase: Phase, index: int, step: int, now: float) -> bool:
        """Whether an answer of `step` counts: only the one its current round waits for."""
        return step == self.stepping.t and self.barrier.answer(phase, index, now)

    def answered(self) -> None:
        """Close every complete round: the world does its part and the next round opens."""
        cost, stepping = self.stepping.cost, self.stepping
        while self.barrier.complete:
            now = time.monotonic()
            if self.barrier.phase is Phase.TARGETS:
                with cost.timed("world"):
                    stepping.move_targets()
                    stepping.publish_agent_inputs()
                self.barrier.open(Phase.PERCEIVE, now)
            elif self.barrier.phase is Phase.PERCEIVE:
                with cost.timed("link"):
                    stepping.relay_beacons()
                self.barrier.open(Phase.DECIDE, now)
            else:
                with cost.timed("world"):
                    stepping.move_agents()
                if stepping.t >= self.steps:
                    return self.finish()
                with cost.timed("world"):
                    self.start_step(now)

    def start_step(self, now: float) -> None:
        self.stepping.start_step()
        self.barrier.open(Phase.TARGETS, now)

    def watch(self, now: float) -> None:
        """Past a round's deadline the members still silent are dead, and the round closes without them."""
        if dead := self.barrier.overdue(now):
            self.stepping.declare_dead(dead)
            self.answered()
