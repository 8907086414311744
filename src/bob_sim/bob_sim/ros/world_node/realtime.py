"""The realtime driver: the world ticks at `rate` Hz on a wall-clock timer and uses whatever answers have
arrived; a node silent for `timeout` seconds is dead. How late each tick fires is recorded (lateness)."""

import time
from collections.abc import Callable

from bob_sim.ros.world_node.barrier import Barrier, Group, Phase
from bob_sim.ros.world_node.stepping import Stepping


class Realtime:
    def __init__(
        self, stepping: Stepping, barrier: Barrier, steps: int, rate: float, finish: Callable[[], None]
    ) -> None:
        self.stepping, self.barrier, self.steps, self.rate, self.finish = stepping, barrier, steps, rate, finish
        self.ticks, self.origin = 0, 0.0

    def begin(self, now: float, every: Callable[[float, Callable[[], None]], object]) -> None:
        """Every node is ready: tick from now on (`every(period, callback)`: a wall-clock timer)."""
        self.barrier.phase, self.origin = Phase.RUNNING, now
        every(1.0 / self.rate, self.tick)

    def accepted(self, group: Group, _phase: Phase, index: int, _step: int, now: float) -> bool:
        """Every answer counts (of whichever step); it shows the member alive."""
        self.barrier.heard(group, index, now)
        return True

    def answered(self) -> None:
        """Nothing to do: the next tick uses the answer."""

    def watch(self, now: float) -> None:
        """Nothing to do: the ticks find the silent members."""

    def tick(self) -> None:
        """Finish the current step with the commands held, then start the next."""
        now = time.monotonic()
        self.ticks += 1
        stepping, cost = self.stepping, self.stepping.cost
        stepping.record.lateness.append(now - (self.origin + self.ticks / self.rate))
        stepping.declare_dead(self.barrier.silent(now))
        if stepping.t:
            with cost.timed("world"):
                stepping.move_targets()
                stepping.move_agents()
            with cost.timed("link"):
                stepping.relay_beacons()
        if stepping.t >= self.steps:
            return self.finish()
        with cost.timed("world"):
            stepping.start_step()
            stepping.publish_agent_inputs()
