"""The world node: the simulated world (bob_sim.world.step.World) and its /clock over ROS 2 topics.

It publishes each target's pose, contacts and other targets, each buoy's pose and detections, each
buoy's inbox (the link layer relays each step's beacons, one message per buoy) and the snapshots,
and applies the commands it receives. Which answers a step waits for, and who is dead, is the
barrier's business (bob_sim.ros.world_node.barrier); what is reported, the record's (bob_sim.ros.world_node.record)
and, once a second on /diagnostics, bob_sim.ros.world_node.diagnostics'. Dead and rejoined nodes are also
logged through the node's logger (so they reach /rosout).

Start-up is a data round trip with every agent and target (bob_sim.ros.world_node.handshake). Step 1 starts when
every node has answered and every topic the world publishes is matched; a restarted agent rejoins the
same way.

lockstep: a step has three rounds (targets answer, agents broadcast beacons, agents command) and the
world moves on when every live node has answered; a node silent for `timeout` seconds is dead.
realtime: the world ticks at `rate` Hz on a wall-clock timer and uses whatever has arrived.
"""

import sys
import time
from array import array
from pathlib import Path

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, UInt32MultiArray

from bob_interfaces import topics
from bob_interfaces.beacon import MessageError, beacon_values
from bob_interfaces.events import WAITING_EVERY_S, Event, emit
from bob_interfaces.params import params_of
from bob_interfaces.randomness import run_key
from bob_interfaces.ros import messages, qos, spinning
from bob_interfaces.ros.diagnostics import DiagnosticsTopic
from bob_interfaces.ros.parameters import declare
from bob_interfaces.steps import StepClock
from bob_sim.ros.world_node.barrier import Barrier, Group, Phase
from bob_sim.ros.world_node.diagnostics import WorldDiagnostics
from bob_sim.ros.world_node.handshake import Handshake
from bob_sim.ros.world_node.record import StepCost, WorldRecord
from bob_sim.ros.world_node.settings import WorldSettings, fleet_scenario
from bob_sim.world.step import World

AGENT_INPUTS = ((PoseStamped, topics.POSE), (PoseArray, topics.DETECTIONS), (Float64MultiArray, topics.INBOX))
TARGET_INPUTS = (
    (PoseStamped, topics.TARGET_POSE),
    (PoseArray, topics.TARGET_CONTACTS),
    (PoseArray, topics.TARGET_OTHERS),
)


class WorldNode(Node):
    def __init__(self) -> None:
        super().__init__("world")
        self.settings = s = WorldSettings(**declare(self, params_of(WorldSettings)))
        self.scenario = sc = fleet_scenario(s.scenario_file)
        self.world = World(sc, run_key(sc.run.seed))
        now = time.monotonic()
        names = [topics.buoy_name(i) for i in range(sc.agents)]
        self.barrier = Barrier(names, [topics.target_name(m) for m in range(sc.target_count)], s.timeout, now)
        self.record = WorldRecord(Path(s.out_dir) if s.out_dir else None, s.record_trajectory, s.progress_every, now)
        self.clock = StepClock(s.seconds_per_step)
        self.t = 0
        self.beacons: dict[int, array] = {}
        self.modes = [topics.SEARCH] * sc.agents
        self.ticks, self.tick_origin = 0, 0.0
        self.finished = False
        self.startup_problem: dict[str, list[str]] = {}
        self.waiting_told = now  # when the start-up's last WAITING event went out
        self.cost = StepCost()
        self._make_endpoints()
        self.handshake = Handshake(self.barrier, self.clock, self.agent_pubs, self.target_pubs)
        self.create_timer(0.05, self.on_watchdog)
        health = WorldDiagnostics(s, self.barrier, self.record)
        self.diagnostics = DiagnosticsTopic(self, lambda: health.report(self.t, time.monotonic()))

    def _make_endpoints(self) -> None:
        profile, pub = qos.STEP_QOS, self.create_publisher
        self.clock_pub = pub(Clock, topics.CLOCK, profile)
        self.swarm_agents_pub = pub(PoseArray, topics.SWARM_AGENTS, qos.SNAPSHOT_QOS)
        self.swarm_targets_pub = pub(PoseArray, topics.SWARM_TARGETS, qos.SNAPSHOT_QOS)
        self.modes_pub = pub(UInt32MultiArray, topics.SWARM_MODES, qos.SNAPSHOT_QOS)
        sub = self.create_subscription
        self.agent_pubs = []
        for i in range(self.scenario.agents):
            ns = topics.buoy_name(i)  # relative: under the world's namespace (bob-fleet --namespace)
            self.agent_pubs.append(tuple(pub(t, f"{ns}/{n}", profile) for t, n in AGENT_INPUTS))
            sub(Float64MultiArray, f"{ns}/{topics.BEACON}", lambda m, i=i: self.on_beacon(i, m), profile)
            sub(TwistStamped, f"{ns}/{topics.CMD_VEL}", lambda m, i=i: self.on_command(Group.AGENTS, i, m), profile)
        self.target_pubs = []
        for m in range(self.scenario.target_count):
            ns = topics.target_name(m)
            self.target_pubs.append(tuple(pub(t, f"{ns}/{n}", profile) for t, n in TARGET_INPUTS))
            sub(
                TwistStamped,
                f"{ns}/{topics.TARGET_CMD_VEL}",
                lambda msg, m=m: self.on_command(Group.TARGETS, m, msg),
                profile,
            )

    def _unmatched(self) -> list[str]:
        """The topics this node publishes that no subscriber has matched yet; the fleet snapshots until the
        `snapshot_reader` node (metrics) has matched them, and /clock until the `clock_reader` node has
        (a recorder also reads the snapshots, so a count of one would not tell that metrics hears step 1)."""
        pubs = [p for group in (*self.agent_pubs, *self.target_pubs) for p in group] + [self.modes_pub]
        unmatched = [p.topic_name for p in pubs if p.get_subscription_count() == 0]
        snapshots = (self.swarm_agents_pub, self.swarm_targets_pub, self.modes_pub)
        readers = [(pub, self.settings.snapshot_reader) for pub in snapshots]
        readers.append((self.clock_pub, self.settings.clock_reader))
        for pub, reader in readers:
            if reader and not spinning.matched_by(self, pub, reader) and pub.topic_name not in unmatched:
                unmatched.append(pub.topic_name)
        return unmatched

    # ---- inputs ----

    def on_beacon(self, i: int, msg: Float64MultiArray) -> None:
        try:
            rows = messages.read_beacon_rows(msg)
        except MessageError as error:
            return self.record.rejected.reject("beacon_" + error.reason)
        if len(rows) != 1 or rows[0].sender != i:
            return self.record.rejected.reject("beacon_sender_mismatch")
        row = rows[0]
        if not self._accepted(Group.AGENTS, Phase.PERCEIVE, i, row.step, "beacon"):
            return
        self.beacons[i] = array("d", beacon_values(row))
        self.modes[i] = topics.TRACK if row.tracking else topics.SEARCH
        self._advance()

    def on_command(self, group: Group, index: int, msg: TwistStamped) -> None:
        try:
            step, vx, vy = messages.read_twist(msg, self.clock)
        except MessageError as error:
            return self.record.rejected.reject("cmd_vel_" + error.reason)
        if not self._accepted(group, Phase.TARGETS if group is Group.TARGETS else Phase.DECIDE, index, step, "cmd_vel"):
            return
        commands = self.world.target_commands if group is Group.TARGETS else self.world.agent_commands
        commands[index] = (vx, vy)
        self._advance()

    def _accepted(self, group: Group, phase: Phase, index: int, step: int, part: str) -> bool:
        """Whether to use a member's message of `step`: step 0 is a hello (not used); realtime uses every
        step; lockstep only the answer its current round waits for."""
        now = time.monotonic()
        if step == 0:
            self.handshake.hello(group, index, part, now)
            return False
        if self.settings.mode == "realtime":
            self.barrier.heard(group, index, now)
            return True
        return step == self.t and self.barrier.answer(phase, index, now)

    # ---- lockstep ----

    def _advance(self) -> None:
        """Close every complete round: the world does its part and the next round opens."""
        while self.barrier.complete:
            now = time.monotonic()
            if self.barrier.phase is Phase.TARGETS:
                with self.cost.timed("world"):
                    self.world.move_targets()
                    self._publish_agent_inputs()
                self.barrier.open(Phase.PERCEIVE, now)
            elif self.barrier.phase is Phase.PERCEIVE:
                with self.cost.timed("link"):
                    self._publish_link_layer()
                self.barrier.open(Phase.DECIDE, now)
            else:
                with self.cost.timed("world"):
                    self.world.move_agents()
                    self._end_step()
                if self.t < self.scenario.run.steps:
                    with self.cost.timed("world"):
                        self._start_step()
                else:
                    return self.finish()

    def _start_step(self) -> None:
        self.t += 1
        now = time.monotonic()
        for i in self.barrier.readmit(now):
            self.world.live[i] = True
            self.beacons.pop(i, None)
            self.record.came_back(self.barrier.agents[i].name, self.t)
            self.get_logger().info(f"{self.barrier.agents[i].name} rejoined at step {self.t}")
        if self.t == 1:
            self.record.first_step_at = now
        stamp = messages.step_stamp(self.clock, self.t)
        self.clock_pub.publish(Clock(clock=stamp))
        world = self.world
        self.swarm_agents_pub.publish(messages.pose_array(world.agents, stamp, world.agent_headings))
        self.swarm_targets_pub.publish(messages.pose_array(world.targets, stamp, world.target_headings))
        for m, seen in enumerate(world.target_inputs()):
            if self.barrier.targets[m].alive:
                pose, contacts, others = self.target_pubs[m]
                pose.publish(messages.pose_stamped(*seen.pose, stamp, world.target_headings[m]))
                contacts.publish(messages.pose_array(seen.contacts, stamp))
                others.publish(messages.pose_array(seen.others, stamp))
        if self.settings.mode == "lockstep":
            self.barrier.open(Phase.TARGETS, now)

    def _end_step(self) -> None:
        self.record.step_ended(self.t, self.world.agents + self.world.targets, time.monotonic())

    # ---- realtime ----

    def on_tick(self) -> None:
        """One realtime tick: finish the current step with the commands held, then start the next."""
        now = time.monotonic()
        self.ticks += 1
        self.record.lateness.append(now - (self.tick_origin + self.ticks / self.settings.rate))
        self._declare_dead(self.barrier.silent(now))
        if self.t:
            with self.cost.timed("world"):
                self.world.move_targets()
                self.world.move_agents()
                self._end_step()
            with self.cost.timed("link"):
                self._publish_link_layer()
        if self.t >= self.scenario.run.steps:
            return self.finish()
        with self.cost.timed("world"):
            self._start_step()
            self._publish_agent_inputs()

    # ---- publishing ----

    def _publish_agent_inputs(self) -> None:
        stamp = messages.step_stamp(self.clock, self.t)
        for i, seen in self.world.agent_inputs(self.t).items():
            pose, detections, _ = self.agent_pubs[i]
            pose.publish(messages.pose_stamped(*seen.pose, stamp, self.world.agent_headings[i]))
            detections.publish(messages.pose_array(seen.detections, stamp))

    def _publish_link_layer(self) -> None:
        """Each live buoy's inbox (the other live buoys' latest beacons as the link delivers them); the modes."""
        modes = [mode if alive else topics.DEAD for mode, alive in zip(self.modes, self.world.live, strict=True)]
        self.modes_pub.publish(messages.modes_message(self.t, modes))
        for i, rows in self.world.deliver(self.t, self.beacons).items():
            self.agent_pubs[i][2].publish(messages.beacon_rows_message(rows))

    # ---- liveness and the end ----

    def _declare_dead(self, dead: list[tuple[Group, int]]) -> None:
        for group, index in dead:
            if group is Group.AGENTS:
                self.world.live[index] = False
            name = self.barrier.groups[group][index].name
            self.record.died(name, self.t)
            self.get_logger().warning(
                f"{name} declared dead at step {self.t}: silent for more than {self.settings.timeout:g} s"
            )

    def on_watchdog(self) -> None:
        now = time.monotonic()
        if self.barrier.phase is not Phase.DONE:
            self.handshake.probe(now)
        if self.barrier.phase is Phase.STARTUP:
            self._check_startup(now)
        elif dead := self.barrier.overdue(now):
            self._declare_dead(dead)
            self._advance()

    def _check_startup(self, now: float) -> None:
        if self.barrier.all_ready() and not self._unmatched():
            emit(Event.READY, startup_s=now - self.record.started)
            if self.settings.mode == "realtime":
                self.barrier.phase, self.tick_origin = Phase.RUNNING, now
                self.create_timer(1.0 / self.settings.rate, self.on_tick)
            else:
                self._start_step()
        elif now - self.record.started > self.settings.startup_timeout:
            self.startup_problem = {"startup_missing": self.barrier.not_ready(), "startup_unmatched": self._unmatched()}
            emit(Event.STARTUP_FAILED, missing=self.barrier.not_ready(), unmatched=self._unmatched())
            self.finish(ok=False)
        elif now - self.waiting_told >= WAITING_EVERY_S:
            self.waiting_told = now
            emit(Event.WAITING, elapsed_s=now - self.record.started, missing=self.barrier.not_ready())

    def finish(self, ok: bool = True) -> None:
        if self.finished:
            return
        self.finished = True
        self.barrier.phase = Phase.DONE
        extra = {"requested_rate": self.settings.rate} if self.settings.mode == "realtime" else {}
        now = time.monotonic()
        cost = self.cost.per_step(self.t, now - self.record.first_step_at if self.record.first_step_at else 0.0)
        summary = self.record.summary(
            ok, self.settings.mode, self.t, now, **self.startup_problem, **extra, cost_ms_per_step=cost
        )
        self.record.write(summary)
        if ok:  # a completed run, still spinning: the metrics node must get the last /swarm/modes
            spinning.wait_for_acks(self.publishers, 2.0)


def main(args: list[str] | None = None) -> int:
    return spinning.run_finishing("bob-world", WorldNode, args, lambda node: node.finish(ok=False))


if __name__ == "__main__":
    sys.exit(main())
