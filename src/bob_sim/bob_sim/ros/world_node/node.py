"""The world node: the simulated world (bob_sim.world.step.World) and its /clock over ROS 2 topics.

It publishes each target's and each buoy's inputs, each buoy's inbox and the snapshots, and takes the
buoys' beacons and everyone's commands (bob_sim.ros.world_node.endpoints). Start-up is a data round trip
with every agent and target (.handshake): step 1 starts when every node has answered and every topic the
world publishes is matched; a restarted agent rejoins the same way. Then a driver runs the steps (.stepping):
lockstep (.lockstep) waits for every live node each round, realtime (.realtime) ticks at `rate` Hz. Who is
dead is the barrier's business (.barrier); what is reported, the record's (.record) and, once a second on
/diagnostics, .diagnostics'.
"""

import sys
import time
from pathlib import Path

from geometry_msgs.msg import TwistStamped
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from bob_interfaces import topics
from bob_interfaces.beacon import MessageError
from bob_interfaces.events import WAITING_EVERY_S, Event, emit
from bob_interfaces.params import params_of
from bob_interfaces.randomness import run_key
from bob_interfaces.ros import messages, spinning
from bob_interfaces.ros.diagnostics import DiagnosticsTopic
from bob_interfaces.ros.parameters import declare
from bob_interfaces.steps import StepClock
from bob_sim.ros.world_node.barrier import Barrier, Group, Phase
from bob_sim.ros.world_node.diagnostics import WorldDiagnostics
from bob_sim.ros.world_node.endpoints import WorldEndpoints
from bob_sim.ros.world_node.handshake import Handshake
from bob_sim.ros.world_node.lockstep import Lockstep
from bob_sim.ros.world_node.realtime import Realtime
from bob_sim.ros.world_node.record import WorldRecord
from bob_sim.ros.world_node.settings import WorldSettings, fleet_scenario
from bob_sim.ros.world_node.stepping import Stepping
from bob_sim.world.step import World

COMMAND_PHASE = {Group.TARGETS: Phase.TARGETS, Group.AGENTS: Phase.DECIDE}


class WorldNode(Node):
    def __init__(self) -> None:
        super().__init__("world")
        self.settings = s = WorldSettings(**declare(self, params_of(WorldSettings)))
        self.scenario = sc = fleet_scenario(s.scenario_file)
        now = time.monotonic()
        names = [topics.buoy_name(i) for i in range(sc.agents)]
        self.barrier = Barrier(names, [topics.target_name(m) for m in range(sc.target_count)], s.timeout, now)
        self.record = WorldRecord(Path(s.out_dir) if s.out_dir else None, s.record_trajectory, s.progress_every, now)
        self.clock = StepClock(s.seconds_per_step)
        self.endpoints = WorldEndpoints(self, sc.agents, sc.target_count, self.on_beacon, self.on_command)
        world = World(sc, run_key(sc.run.seed))
        self.stepping = Stepping(world, self.barrier, self.record, self.endpoints, self.clock, self.get_logger())
        steps, finish = sc.run.steps, self.finish
        lockstep = s.mode == "lockstep"
        self.driver = Lockstep(self.stepping, self.barrier, steps, finish) if lockstep else Realtime(
            self.stepping, self.barrier, steps, s.rate, finish
        )  # fmt: skip
        self.handshake = Handshake(self.barrier, self.clock, self.endpoints.agent_pubs, self.endpoints.target_pubs)
        self.finished = False
        self.startup_problem: dict[str, list[str]] = {}
        self.waiting_told = now  # when the start-up's last WAITING event went out
        self.create_timer(0.05, self.on_watchdog)
        health = WorldDiagnostics(s, self.barrier, self.record)
        self.diagnostics = DiagnosticsTopic(self, lambda: health.report(self.stepping.t, time.monotonic()))

    # ---- answers ----

    def on_beacon(self, i: int, msg: Float64MultiArray) -> None:
        try:
            rows = messages.read_beacon_rows(msg)
        except MessageError as error:
            return self.record.rejected.reject("beacon_" + error.reason)
        if len(rows) != 1 or rows[0].sender != i:
            return self.record.rejected.reject("beacon_sender_mismatch")
        if self.accepted(Group.AGENTS, Phase.PERCEIVE, i, rows[0].step, "beacon"):
            self.stepping.take_beacon(i, rows[0])
            self.driver.answered()

    def on_command(self, group: Group, index: int, msg: TwistStamped) -> None:
        try:
            step, vx, vy = messages.read_twist(msg, self.clock)
        except MessageError as error:
            return self.record.rejected.reject("cmd_vel_" + error.reason)
        if self.accepted(group, COMMAND_PHASE[group], index, step, "cmd_vel"):
            self.stepping.take_command(group, index, vx, vy)
            self.driver.answered()

    def accepted(self, group: Group, phase: Phase, index: int, step: int, part: str) -> bool:
        """Whether to use a member's answer of `step`: step 0 is a hello (not used); else the driver says."""
        now = time.monotonic()
        if step == 0:
            self.handshake.hello(group, index, part, now)
            return False
        return self.driver.accepted(group, phase, index, step, now)

    # ---- start-up, liveness and the end ----

    def on_watchdog(self) -> None:
        now = time.monotonic()
        if self.barrier.phase is not Phase.DONE:
            self.handshake.probe(now)
        if self.barrier.phase is Phase.STARTUP:
            self.check_startup(now)
        elif self.barrier.phase is not Phase.DONE:
            self.driver.watch(now)

    def check_startup(self, now: float) -> None:
        missing, elapsed = self.barrier.not_ready(), now - self.record.started
        if not missing and not self.endpoints.unmatched(self.settings):
            emit(Event.READY, startup_s=elapsed)
            self.driver.begin(now, self.create_timer)
        elif elapsed > self.settings.startup_timeout:
            unmatched = self.endpoints.unmatched(self.settings)
            self.startup_problem = {"startup_missing": missing, "startup_unmatched": unmatched}
            emit(Event.STARTUP_FAILED, missing=missing, unmatched=unmatched)
            self.finish(ok=False)
        elif now - self.waiting_told >= WAITING_EVERY_S:
            self.waiting_told = now
            emit(Event.WAITING, elapsed_s=elapsed, missing=missing)

    def finish(self, ok: bool = True) -> None:
        if self.finished:
            return
        self.finished = True
        self.barrier.phase = Phase.DONE
        extra = {"requested_rate": self.settings.rate} if self.settings.mode == "realtime" else {}
        now, step, first = time.monotonic(), self.stepping.t, self.record.first_step_at
        cost = self.stepping.cost.per_step(step, now - first if first else 0.0)
        summary = self.record.summary(ok, self.settings.mode, step, now, **self.startup_problem, **extra,
                                      cost_ms_per_step=cost)  # fmt: skip
        self.record.write(summary)
        if ok:  # a completed run, still spinning: the metrics node must get the last /swarm/modes
            spinning.wait_for_acks(self.publishers, 2.0)


def main(args: list[str] | None = None) -> int:
    return spinning.run_finishing("bob-world", WorldNode, args, lambda node: node.finish(ok=False))


if __name__ == "__main__":
    sys.exit(main())
