"""The world node: owns the simulated state and /clock, simulates sensing, and is the link layer.

It integrates the agents' and targets' velocity commands with the kinematics of MODEL.md, publishes
each buoy's pose and detections and each target's pose, contacts and neighbours, and relays each
step's beacons to every buoy in one inbox message. Progress and events go to stdout as JSON lines
for the orchestrator.

lockstep: a step has three rounds (targets answer, agents broadcast beacons, agents command) and the
world moves on when every live node has answered; a node silent for `timeout` seconds is dead.
realtime: the world ticks at `rate` Hz on a wall-clock timer and uses whatever has arrived.
"""

import json
import sys
import time
from array import array
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, UInt32MultiArray

from bob_interfaces import messages, spinning, topics
from bob_interfaces.randomness import run_key
from bob_interfaces.ros_params import declare, floating, integer, text
from bob_interfaces.validation import ParameterError, check_choice
from bob_sim.ros.link import LinkLayer
from bob_sim.scenario import load_scenario
from bob_sim.world.kinematics import agent_bound, clamp
from bob_sim.world.placement import agent_start, target_start
from bob_sim.world.sensing import contacts, detections

MODES = ("lockstep", "realtime")
PARAMETERS = {
    "scenario_file": text("", "resolved scenario YAML (bob-fleet writes it)"),
    "mode": text("lockstep", "lockstep or realtime"),
    "rate": floating(10.0, "realtime: steps per second of wall time", 1e-3, 1e4),
    "timeout": floating(5.0, "seconds a node may stay silent before it is declared dead", 0.01, 3600.0),
    "startup_timeout": floating(120.0, "seconds to wait for every node to be ready", 1.0, 36000.0),
    "seconds_per_step": floating(1.0, "sim time per step on /clock", 1e-6, 1e6),
    "out_dir": text("", "where to write world.json (and trajectory.npz)"),
    "record_trajectory": integer(0, "1: save every step's positions to trajectory.npz", 0, 1),
    "progress_every": floating(1.0, "seconds between progress events", 0.05, 3600.0),
    "link_loss": floating(0.0, "probability that a beacon does not reach a buoy", 0.0, 0.999),
    "link_delay": integer(0, "largest delay of a beacon in steps (uniform 0..link_delay)", 0, 1000),
    "clock_reader": text("", "a node whose /clock subscription step 1 waits for (bob-fleet --record: recorder)"),
}


def emit(event: str, **fields: object) -> None:
    """One JSON line on stdout for the orchestrator."""
    print(json.dumps({"event": event, **fields}), flush=True)


class Member:
    """A simulated body with the node that drives it: position, held command, liveness."""

    def __init__(self, name: str, x: float, y: float) -> None:
        self.name = name
        self.x, self.y = x, y
        self.command = (0.0, 0.0)
        self.alive = True
        self.ready = False
        self.rejoining = False
        self.heard = time.monotonic()


class WorldNode(Node):
    def __init__(self) -> None:
        super().__init__("world")
        value = declare(self, PARAMETERS)
        self.mode = check_choice("mode", value["mode"], MODES)
        if not value["scenario_file"]:
            raise ParameterError("scenario_file", "", "the path of a scenario YAML file")
        sc = self.scenario = load_scenario(value["scenario_file"])
        self.timeout, self.startup_timeout = value["timeout"], value["startup_timeout"]
        self.out_dir = Path(value["out_dir"]) if value["out_dir"] else None
        self.record = bool(value["record_trajectory"])
        self.progress_every = value["progress_every"]
        self.clock_reader = value["clock_reader"]
        self.step_clock = messages.StepClock(value["seconds_per_step"])
        self.rate = value["rate"]
        self.rho, self.arena = sc.world.sensing_radius, sc.world.arena
        self.bound = agent_bound(sc.world.arena, sc.world.wall_margin)
        key = run_key(sc.run.seed)
        self.agents = [Member(f"bob_{i}", *agent_start(key, i, self.arena)) for i in range(sc.agents)]
        self.link = LinkLayer(sc.agents, key, value["link_loss"], value["link_delay"])
        self.targets = [Member(f"target_{m}", *target_start(key, m, self.arena)) for m in range(sc.target_count)]
        self.t = 0
        self.phase = "startup"
        self.waiting: set[int] = set()
        self.deadline = 0.0
        self.beacons: dict[int, array] = {}
        self.modes = [topics.SEARCH] * sc.agents
        self.rejected: dict[str, int] = {}
        self.dead: list[dict] = []
        self.rejoined: list[dict] = []
        self.trajectory: list[np.ndarray] = []
        self.started = time.monotonic()
        self.first_step_at = 0.0
        self.last_progress = 0.0
        self.lateness: list[float] = []  # realtime: how late each tick fired (s)
        self.tick_origin = 0.0
        self.ticks = 0
        self.finished = False
        self.startup_missing: list[str] = []
        self.startup_unmatched: list[str] = []
        self._make_endpoints()
        self.create_timer(0.05, self.on_watchdog)

    # ---- endpoints ----

    def _make_endpoints(self) -> None:
        qos = topics.STEP_QOS
        pub = self.create_publisher
        self.clock_pub = pub(Clock, topics.CLOCK, qos)
        snapshot_qos = topics.SNAPSHOT_QOS
        self.swarm_agents_pub = pub(PoseArray, topics.SWARM_AGENTS, snapshot_qos)
        self.swarm_targets_pub = pub(PoseArray, topics.SWARM_TARGETS, snapshot_qos)
        self.modes_pub = pub(UInt32MultiArray, topics.SWARM_MODES, snapshot_qos)
        self.pose_pubs, self.detection_pubs, self.inbox_pubs = [], [], []
        for i in range(len(self.agents)):
            ns = topics.buoy_namespace(i)
            self.pose_pubs.append(pub(PoseStamped, f"{ns}/{topics.POSE}", qos))
            self.detection_pubs.append(pub(PoseArray, f"{ns}/{topics.DETECTIONS}", qos))
            self.inbox_pubs.append(pub(Float64MultiArray, f"{ns}/{topics.INBOX}", qos))
            self.create_subscription(
                Float64MultiArray, f"{ns}/{topics.BEACON}", lambda m, i=i: self.on_beacon(i, m), qos
            )
            self.create_subscription(
                TwistStamped, f"{ns}/{topics.CMD_VEL}", lambda m, i=i: self.on_agent_cmd(i, m), qos
            )
        self.target_pubs = []
        for m in range(len(self.targets)):
            ns = topics.target_namespace(m)
            self.target_pubs.append(
                (
                    pub(PoseStamped, f"{ns}/{topics.TARGET_POSE}", qos),
                    pub(PoseArray, f"{ns}/{topics.TARGET_CONTACTS}", qos),
                    pub(PoseArray, f"{ns}/{topics.TARGET_OTHERS}", qos),
                )
            )
            self.create_subscription(
                TwistStamped, f"{ns}/{topics.TARGET_CMD_VEL}", lambda msg, m=m: self.on_target_cmd(m, msg), qos
            )

    def _all_matched(self) -> bool:
        return not self._unmatched()

    def _unmatched(self) -> list[str]:
        """The topics this node publishes that no subscriber has matched yet."""
        pubs = [
            *self.pose_pubs,
            *self.detection_pubs,
            *self.inbox_pubs,
            *(p for trio in self.target_pubs for p in trio),
        ]
        unmatched = [p.topic_name for p in [*pubs, self.modes_pub] if p.get_subscription_count() == 0]
        if self.clock_reader and not self._clock_reader_matched():
            unmatched.append(self.clock_pub.topic_name)
        return unmatched

    def _clock_reader_matched(self) -> bool:
        """`clock_reader` (the recorder, which subscribes to /clock last, once it hears every topic it
        records) has a /clock subscription, and /clock has matched every subscription known."""
        readers = self.get_subscriptions_info_by_topic(self.clock_pub.topic_name)
        known = any(reader.node_name == self.clock_reader for reader in readers)
        return known and self.clock_pub.get_subscription_count() >= len(readers)

    # ---- inputs ----

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def on_beacon(self, i: int, msg: Float64MultiArray) -> None:
        try:
            rows = messages.read_beacon_rows(msg)
        except messages.MessageError as error:
            return self.reject("beacon_" + error.reason)
        if len(rows) != 1 or rows[0].sender != i:
            return self.reject("beacon_sender_mismatch")
        agent, row = self.agents[i], rows[0]
        agent.heard = time.monotonic()
        if row.step == 0:
            agent.ready = True
            if not agent.alive and self.phase != "done":
                agent.rejoining = True  # a restarted agent: it takes part again from the next step
            return
        if self.mode == "realtime":
            self.beacons[i] = array("d", messages.beacon_values(row))
            self.modes[i] = topics.TRACK if row.tracking else topics.SEARCH
        elif self.phase == "perceive" and row.step == self.t and i in self.waiting:
            self.beacons[i] = array("d", messages.beacon_values(row))
            self.modes[i] = topics.TRACK if row.tracking else topics.SEARCH
            self._answered(i)

    def on_agent_cmd(self, i: int, msg: TwistStamped) -> None:
        self._on_command(self.agents[i], i, msg, "decide")

    def on_target_cmd(self, m: int, msg: TwistStamped) -> None:
        self._on_command(self.targets[m], m, msg, "targets")

    def _on_command(self, member: Member, index: int, msg: TwistStamped, phase: str) -> None:
        try:
            step, vx, vy = messages.read_twist(msg, self.step_clock)
        except messages.MessageError as error:
            return self.reject("cmd_vel_" + error.reason)
        member.heard = time.monotonic()
        if step == 0:
            member.ready = True
            return
        if self.mode == "realtime":
            member.command = (vx, vy)
        elif self.phase == phase and step == self.t and index in self.waiting:
            member.command = (vx, vy)
            self._answered(index)

    def _answered(self, index: int) -> None:
        self.waiting.discard(index)
        if not self.waiting:
            self._advance_phase()

    # ---- lockstep ----

    def _advance_phase(self) -> None:
        if self.phase == "targets":
            self._move(self.targets, self.arena / 2.0)
            self._publish_agent_inputs()
            self._await("perceive", self.agents)
        elif self.phase == "perceive":
            self._publish_link_layer()
            self._await("decide", self.agents)
        elif self.phase == "decide":
            self._move(self.agents, self.bound)
            self._end_step()
            if self.t < self.scenario.run.steps:
                self._start_step()
            else:
                self.finish()

    def _await(self, phase: str, members: list[Member]) -> None:
        self.phase = phase
        self.waiting = {i for i, m in enumerate(members) if m.alive}
        self.deadline = time.monotonic() + self.timeout
        if not self.waiting:
            self._advance_phase()

    def _start_step(self) -> None:
        self.t += 1
        self._readmit()
        if self.t == 1:
            self.first_step_at = time.monotonic()
        self._publish_step_start()
        self._publish_target_inputs()
        if self.mode == "lockstep":
            self._await("targets", self.targets)

    # ---- realtime ----

    def on_tick(self) -> None:
        """One realtime tick: finish the current step with the commands held, then start the next."""
        now = time.monotonic()
        self.ticks += 1
        self.lateness.append(now - (self.tick_origin + self.ticks / self.rate))
        self._expire_silent(now)
        if self.t:
            self._move(self.targets, self.arena / 2.0)
            self._move(self.agents, self.bound)
            self._end_step()
            self._publish_link_layer()
        if self.t >= self.scenario.run.steps:
            return self.finish()
        self._start_step()
        self._publish_agent_inputs()

    def _expire_silent(self, now: float) -> None:
        for kind in (self.agents, self.targets):
            for member in kind:
                if member.alive and now - member.heard > self.timeout:
                    self._declare_dead(member)

    # ---- publishing ----

    def _publish_step_start(self) -> None:
        stamp = self.step_clock.stamp(self.t)
        self.clock_pub.publish(Clock(clock=stamp))
        self.swarm_agents_pub.publish(messages.pose_array([(a.x, a.y) for a in self.agents], stamp))
        self.swarm_targets_pub.publish(messages.pose_array([(o.x, o.y) for o in self.targets], stamp))

    def _publish_target_inputs(self) -> None:
        stamp = self.step_clock.stamp(self.t)
        live = [(a.x, a.y) for a in self.agents if a.alive]
        starts = [(o.x, o.y) for o in self.targets]
        for m, target in enumerate(self.targets):
            if not target.alive:
                continue
            pose_pub, contacts_pub, others_pub = self.target_pubs[m]
            touching = [live[i] for i in contacts(starts[m], live, self.rho)]
            others = [p for q, p in enumerate(starts) if q != m and self.targets[q].alive]
            pose_pub.publish(messages.pose_stamped(target.x, target.y, stamp))
            contacts_pub.publish(messages.pose_array(touching, stamp))
            others_pub.publish(messages.pose_array(others, stamp))

    def _publish_agent_inputs(self) -> None:
        stamp = self.step_clock.stamp(self.t)
        seen = [(o.x, o.y) for o in self.targets]
        for i, agent in enumerate(self.agents):
            if agent.alive:
                self.pose_pubs[i].publish(messages.pose_stamped(agent.x, agent.y, stamp))
                self.detection_pubs[i].publish(
                    messages.pose_array(detections((agent.x, agent.y), seen, self.rho), stamp)
                )

    def _publish_link_layer(self) -> None:
        """Each live buoy's inbox: the other live buoys' latest beacons as the link delivers them; the modes."""
        modes = [self.modes[i] if a.alive else topics.DEAD for i, a in enumerate(self.agents)]
        self.modes_pub.publish(messages.modes_message(self.t, modes))
        sent = {i: row for i, row in self.beacons.items() if self.agents[i].alive}
        recipients = [i for i, a in enumerate(self.agents) if a.alive]
        for i, rows in self.link.deliver(self.t, sent, recipients).items():
            self.inbox_pubs[i].publish(messages.beacon_rows_message(rows))

    # ---- kinematics and bookkeeping ----

    def _move(self, members: list[Member], bound: float) -> None:
        """x += v, each coordinate clamped to [-bound, bound]; the dead do not move."""
        for member in members:
            if member.alive:
                vx, vy = member.command
                member.x, member.y = clamp(member.x + vx, bound), clamp(member.y + vy, bound)

    def _end_step(self) -> None:
        if self.record:
            self.trajectory.append(np.array([[a.x, a.y] for a in self.agents + self.targets]))
        now = time.monotonic()
        if now - self.last_progress >= self.progress_every:
            self.last_progress = now
            emit("progress", step=self.t, steps_per_second=self.steps_per_second())

    def steps_per_second(self) -> float:
        elapsed = time.monotonic() - self.first_step_at if self.first_step_at else 0.0
        return self.t / elapsed if elapsed > 0 else 0.0

    def _readmit(self) -> None:
        """Bring back the dead agents that said hello again (restarted, with empty memory)."""
        for i, agent in enumerate(self.agents):
            if agent.rejoining:
                agent.alive, agent.rejoining, agent.heard = True, False, time.monotonic()
                self.beacons.pop(i, None)
                self.rejoined.append({"node": agent.name, "step": self.t})
                emit("rejoined", node=agent.name, step=self.t)

    def _declare_dead(self, member: Member) -> None:
        member.alive = False
        member.rejoining = False
        self.dead.append({"node": member.name, "step": self.t})
        emit("dead", node=member.name, step=self.t)

    def on_watchdog(self) -> None:
        now = time.monotonic()
        if self.phase == "startup":
            if all(m.ready for m in self.agents + self.targets) and self._all_matched():
                emit("ready", startup_s=now - self.started)
                self.phase = "running"
                if self.mode == "realtime":
                    self.tick_origin = now
                    self.create_timer(1.0 / self.rate, self.on_tick)
                else:
                    self._start_step()
            elif now - self.started > self.startup_timeout:
                self.startup_missing = [m.name for m in self.agents + self.targets if not m.ready]
                self.startup_unmatched = self._unmatched()
                emit("startup_failed", missing=self.startup_missing, unmatched=self.startup_unmatched)
                self.finish(ok=False)
        elif self.phase in ("targets", "perceive", "decide") and now > self.deadline:
            members = self.targets if self.phase == "targets" else self.agents
            for index in sorted(self.waiting):
                self._declare_dead(members[index])
            self.waiting.clear()
            self._advance_phase()

    def finish(self, ok: bool = True) -> None:
        if self.finished:
            return
        self.finished = True
        self.phase = "done"
        summary = self.summary(ok)
        if self.out_dir:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            (self.out_dir / "world.json").write_text(json.dumps(summary, indent=2) + "\n")
            if self.record and self.trajectory:
                np.savez_compressed(self.out_dir / "trajectory.npz", positions=np.stack(self.trajectory))
        emit("done", **summary)
        if ok:  # a completed run, still spinning (on_exit finishes with ok=False after teardown)
            self._wait_for_acks()

    def _wait_for_acks(self, seconds: float = 2.0) -> None:
        """Let every reader acknowledge the last messages before this process exits: without it, the
        metrics node (and a recorder) were seen to miss the last /swarm/modes, the metrics node then
        never finishing. Bounded, as a dead node's reader never acknowledges."""
        deadline = time.monotonic() + seconds
        for publisher in self.publishers:
            publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))

    def summary(self, ok: bool = True) -> dict:
        record = {
            "ok": ok,
            "mode": self.mode,
            "steps": self.t,
            "steps_per_second": self.steps_per_second(),
            "startup_s": (self.first_step_at or time.monotonic()) - self.started,
            "dead_nodes": self.dead,
            "rejoined_nodes": self.rejoined,
            "rejected": self.rejected,
        }
        if self.startup_missing or self.startup_unmatched:
            record["startup_missing"] = self.startup_missing
            record["startup_unmatched"] = self.startup_unmatched
        if self.mode == "realtime" and self.lateness:
            record["requested_rate"] = self.rate
            record["max_lateness_s"] = max(self.lateness)
            record["mean_lateness_s"] = sum(self.lateness) / len(self.lateness)
        return record


def main(args: list[str] | None = None) -> int:
    return spinning.run_finishing("bob-world", WorldNode, args, lambda node: node.finish(ok=False))


if __name__ == "__main__":
    sys.exit(main())
