"""The recorder node (`bob-fleet --record`): writes the fleet's traffic into a rosbag2 bag as it runs.

It subscribes, with the contract's reliability and durability and a deep buffer, to the fleet-wide
topics (among them /swarm/agents and /swarm/targets: every buoy's and target's position at each step),
each target's pose and cmd_vel, each buoy's beacon, cmd_vel and mode, and /diagnostics and /rosout (so
a failsafe's story, a gate's change of rule or an operator's command, replays with the run), and writes
the serialized messages as received (no deserialisation), so it stays cheap. Each buoy's own pose topic repeats its
/swarm/agents entry and adds half as many messages again, so it is recorded only with the parameter
`poses`.

Namespaces: it subscribes by relative names, so in a fleet namespace (`bob-fleet --namespace NS`, this
node in /NS) it records /NS/swarm/agents, /NS/bob_0/beacon and so on. The bag keeps the contract's
names (/swarm/agents, /bob_0/beacon), so a namespaced recording reads, replays and compares like any
other; bob.json names the namespace it was recorded in.

Readiness: /clock is subscribed last, once every other recorded topic has a publisher and every
buoy's beacon and every target's cmd_vel hello (stamped step 0) has arrived, i.e. those writers have
matched this node. The world waits for this node's /clock subscription (its parameter
`clock_reader`) before step 1, so no step is lost. The hellos themselves are not recorded.

Bag time: the sim time of the step a message belongs to (its header stamp; a beacon's step field;
/swarm/modes' step; the k-th metrics value is step k; a mode, sent on change, and a /diagnostics or
/rosout message, stamped on its node's own clock, take the newest step seen). So the bag's timeline
is the simulation's, equal to the stamps inside the messages and to the recorded /clock, whatever the
wall-clock pace of the run; `ros2 bag play --rate R` replays R steps per second (1 s of sim time per step by default).

The recorder finishes by itself once the last step is in (the metrics of step `steps` and a command
of that step from every buoy alive then), or on SIGINT/SIGTERM; either way the bag is closed.
"""

import math
import struct
import sys
import time
from importlib import import_module
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bob_interfaces import topics
from bob_interfaces.events import Event, emit
from bob_interfaces.node_params import SCENARIO_FILE, SECONDS_PER_STEP
from bob_interfaces.params import Param
from bob_interfaces.ros import qos, spinning
from bob_interfaces.ros.parameters import declare
from bob_interfaces.steps import NS_PER_S, StepClock
from bob_interfaces.validation import ParameterError
from bob_sim.ros.recorder.bag import STORAGES, BagWriter
from bob_sim.scenario import load_scenario
from bob_sim.version import code_version

PARAMETERS = {
    "scenario_file": SCENARIO_FILE,
    "bag_dir": Param("", "the bag directory to create; it must not exist"),
    "poses": Param(0, "1: also record each buoy's pose topic (the same positions as /swarm/agents)", low=0, high=1),
    "seconds_per_step": SECONDS_PER_STEP,
    "version": Param("", "the code version to record (bob-fleet passes its own; default: this process's)"),
    "commit_every": Param(1.0, "time between commits to disk (what a SIGKILL can lose)", unit="s", low=0.01, high=3600),
    "storage": Param("sqlite3", "the bag's storage", choices=tuple(STORAGES)),
}
FLEET = (topics.SWARM_AGENTS, topics.SWARM_TARGETS, topics.SWARM_MODES, topics.METRICS_XI, topics.METRICS_THETA)
PER_TARGET = (topics.TARGET_POSE, topics.TARGET_CMD_VEL)  # cmd_vel last: its hello proves the pose matched too
PER_BUOY = (topics.POSE, topics.CMD_VEL, topics.MODE, topics.BEACON)  # beacon last, for the same reason
ROSOUT = "/rosout"  # ROS's own log topic: at the root in any fleet namespace
# rcl's /rosout publisher: reliable, transient local (a late reader gets the recent lines), keep last 1000
ROSOUT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)  # fmt: skip
ON_NEWEST_STEP = {"std_msgs/msg/UInt8", "diagnostic_msgs/msg/DiagnosticArray", "rcl_interfaces/msg/Log"}
HEADERED = {"geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseArray", "geometry_msgs/msg/TwistStamped"}
STEP_FIELD_FROM_END = 8 * (len(topics.BEACON_FIELDS) - 1)  # a beacon's data[1] (its step), from the end
# Samples each subscription buffers while this process is busy (a commit, a CPU stall). With the
# contract's depth of 10 a stall of 10 steps lost messages here (a 5-buoy fleet runs 160 steps/s).
READER_DEPTH = 1000


def recorded_topics(agents: int, targets: int, poses: bool = False) -> dict[str, tuple[str, QoSProfile]]:
    """The recorded topics with type and QoS from the contract, in subscription order (/clock last)."""
    contract = qos.contract(agents, targets)
    names = [*FLEET]
    names += [f"{topics.target_namespace(m)}/{name}" for m in range(targets) for name in PER_TARGET]
    per_buoy = [name for name in PER_BUOY if poses or name != topics.POSE]
    names += [f"{topics.buoy_namespace(i)}/{name}" for i in range(agents) for name in per_buoy]
    chosen = {name: contract[name] for name in [*names, topics.DIAGNOSTICS]}
    return chosen | {ROSOUT: ("rcl_interfaces/msg/Log", ROSOUT_QOS), topics.CLOCK: contract[topics.CLOCK]}


def reader_qos(offered: QoSProfile) -> QoSProfile:
    """The contract's reliability and durability, with a deeper reader history (it does not affect matching)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(offered.depth, READER_DEPTH),
        reliability=offered.reliability, durability=offered.durability,
    )  # fmt: skip


def message_class(msgtype: str) -> type:
    package, _, name = msgtype.split("/")
    return getattr(import_module(f"{package}.msg"), name)


def header_ns(raw: bytes) -> int:
    """The stamp (ns) of a little-endian CDR message whose first field is a builtin_interfaces/Time."""
    sec, nanosec = struct.unpack_from("<iI", raw, 4)
    return sec * NS_PER_S + nanosec


def beacon_step(raw: bytes) -> int | None:
    """The step field of a serialized beacon (data[1] of its row, the doubles ending the message)."""
    if len(raw) < 4 + STEP_FIELD_FROM_END + 8:
        return None
    step = struct.unpack_from("<d", raw, len(raw) - STEP_FIELD_FROM_END)[0]
    return int(step) if math.isfinite(step) and step >= 0 and step.is_integer() else None


def modes_values(raw: bytes, agents: int) -> tuple[int, ...] | None:
    """[step, mode of each buoy] of a serialized /swarm/modes (uint32s ending the message, after their
    count); None for another shape."""
    count = agents + 1
    start = len(raw) - 4 * count
    if start < 8 or struct.unpack_from("<I", raw, start - 4)[0] != count:
        return None
    return struct.unpack_from(f"<{count}I", raw, start)


class RecorderNode(Node):
    def __init__(self) -> None:
        super().__init__("recorder")
        value = declare(self, PARAMETERS)
        storage = value["storage"]
        for name in ("scenario_file", "bag_dir"):
            if not value[name]:
                raise ParameterError(name, "", "a path (bob-fleet --record sets it)")
        bag_dir = Path(value["bag_dir"])
        if bag_dir.exists():
            raise ParameterError("bag_dir", str(bag_dir), "a path that does not exist yet")
        sc = load_scenario(value["scenario_file"])
        self.agents, self.steps = sc.agents, sc.run.steps
        self.ns_per_step = StepClock(value["seconds_per_step"]).ns_per_step
        self.topics = recorded_topics(sc.agents, sc.target_count, bool(value["poses"]))
        version = value["version"] or code_version()
        namespace = self.get_namespace().rstrip("/")  # the fleet's ("" at the root)
        run = {"seed": sc.run.seed, "config": sc.to_dict(), "version": version, "poses": bool(value["poses"]),
               "namespace": namespace}  # fmt: skip
        self.bag = BagWriter(bag_dir, self.topics, run, storage)
        self.started = time.monotonic()
        self.newest = 0  # the newest step stamp seen (ns)
        self.metric_counts = {topics.METRICS_XI: 0, topics.METRICS_THETA: 0}
        self.cmd_ns = [0] * sc.agents  # each buoy's newest command stamp
        self.final_modes: list[int] | None = None
        self.hellos = {f"{topics.buoy_namespace(i)}/{topics.BEACON}" for i in range(sc.agents)}
        self.hellos |= {f"{topics.target_namespace(m)}/{topics.TARGET_CMD_VEL}" for m in range(sc.target_count)}
        self.heard: set[str] = set()
        self.subs = {name: self._subscribe(name) for name in self.topics if name != topics.CLOCK}
        self.ready_at: float | None = None
        self.ready_cpu = 0.0
        self.finished = False
        self.create_timer(0.05, self.on_watch)
        self.create_timer(value["commit_every"], self.bag.commit)

    # ---- subscriptions: one writer callback per topic ----

    def _subscribe(self, name: str):
        msgtype, qos = self.topics[name]
        callback = self._callback(name, msgtype)
        relative = name if name == ROSOUT else name.lstrip("/")  # under this node's namespace, the fleet's
        return self.create_subscription(message_class(msgtype), relative, callback, reader_qos(qos), raw=True)

    def _callback(self, name: str, msgtype: str):
        connection = self.bag.connections[name]
        if name in self.metric_counts:

            def on_metric(raw: bytes) -> None:
                self.metric_counts[name] += 1
                self.bag.write(connection, self.metric_counts[name] * self.ns_per_step, raw)

            return on_metric
        if name == topics.SWARM_MODES:
            return lambda raw: self._write_stamped(connection, self._on_modes(raw), raw, name)
        if msgtype == "std_msgs/msg/Float64MultiArray":  # a beacon
            return lambda raw: self._write_stamped(connection, self._beacon_ns(raw), raw, name)
        if msgtype in ON_NEWEST_STEP:  # a mode, on change; diagnostics and log lines on their nodes' clocks
            return lambda raw: self.bag.write(connection, self.newest, raw)
        buoy = name.startswith("/bob_") and name.endswith(f"/{topics.CMD_VEL}")
        if buoy:
            index = int(name[len("/bob_") : -len(topics.CMD_VEL) - 1])

            def on_command(raw: bytes) -> None:
                ns = header_ns(raw)
                self.cmd_ns[index] = max(self.cmd_ns[index], ns)
                self._write_stamped(connection, ns, raw, name)

            return on_command
        assert msgtype in HEADERED or name == topics.CLOCK, msgtype
        return lambda raw: self._write_stamped(connection, header_ns(raw), raw, name)

    def _write_stamped(self, connection, ns: int, raw: bytes, name: str) -> None:
        if ns <= 0:  # a readiness hello (step 0): proof that this writer matched us, not part of the run
            self.heard.add(name)
            return
        if ns > self.newest:
            self.newest = ns
        self.bag.write(connection, ns, raw)

    def _beacon_ns(self, raw: bytes) -> int:
        """The beacon's own step as a stamp; the newest step seen if it has none."""
        step = beacon_step(raw)
        return self.newest if step is None else step * self.ns_per_step

    def _on_modes(self, raw: bytes) -> int:
        """The stamp of a /swarm/modes message (the newest step seen if malformed); keeps the last step's."""
        values = modes_values(raw, self.agents)
        if values is None:
            return self.newest
        if values[0] == self.steps:
            self.final_modes = list(values[1:])
        return values[0] * self.ns_per_step

    # ---- readiness and completion ----

    def on_watch(self) -> None:
        if self.ready_at is None:
            matched = all(sub.get_publisher_count() > 0 for sub in self.subs.values())
            if matched and self.hellos <= self.heard:
                self.subs[topics.CLOCK] = self._subscribe(topics.CLOCK)
                self.ready_at, self.ready_cpu = time.monotonic(), time.process_time()
                emit(Event.RECORDER_READY, startup_s=self.ready_at - self.started, topics=len(self.topics))
        elif not self.finished and self._all_in():
            self.finish()

    def _all_in(self) -> bool:
        """The last step's metrics are in, and a command of that step from every buoy alive at it."""
        if self.final_modes is None or min(self.metric_counts.values()) < self.steps:
            return False
        last = self.steps * self.ns_per_step
        return all(ns >= last for ns, mode in zip(self.cmd_ns, self.final_modes, strict=False) if mode != topics.DEAD)

    def finish(self) -> None:
        """Close the bag (idempotent): on completion, on a signal, or when the node is destroyed."""
        if self.finished:
            return
        self.finished = True
        cpu = time.process_time()
        summary = {
            "steps": self.newest // self.ns_per_step,
            "complete": self._all_in(),
            "cpu_s": cpu,  # the process so far, start-up included
            "recording_cpu_s": cpu - self.ready_cpu if self.ready_at else 0.0,  # from readiness to the end
        }
        self.bag.close(summary)
        emit(Event.RECORDER_DONE, **summary)

    def destroy_node(self) -> None:
        self.finish()  # before rcl teardown, which has been seen to hang
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return spinning.run_finishing("bob-recorder", RecorderNode, args, lambda node: node.finish())


if __name__ == "__main__":
    sys.exit(main())
