"""`bob-fleet`: spawn the world, metrics, target and agent nodes as processes and run a scenario.

The run gets its own ROS domain id (leased); each process gets a Fast DDS profile in <run>/dds/ (its
participant id, shared memory only, a segment sized from the fleet). With `--hosts netns` each agent
process runs on a host of its own, a network namespace (bob_sim.ros.fleet.netns), and the world, targets and
metrics on one more; their profiles are UDP only, discovery by initial peers. Every node runs in its
own process group, and all are stopped by group on completion, Ctrl-C or SIGTERM; the namespaces are
deleted then (or, after a SIGKILL, by the next run). The world reports readiness, progress, dead
nodes and its summary as JSON lines; so does the metrics node.

`--namespace NS` pushes every topic and node of the run under /NS (bob_interfaces.topics): the world,
metrics, recorder and viewers run in /NS, the buoys in /NS/bob_<i>, the targets in /NS/target_<m>, and
every process remaps the fleet-wide names (/clock -> /NS/clock, ...). With `--domain-id`, runs in
distinct namespaces share that domain (bob_sim.ros.fleet.domain).
"""

import argparse
import contextlib
import json
import queue
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

from bob_interfaces import events, topics
from bob_interfaces.events import Event
from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet import netns, options, shm_files
from bob_sim.ros.fleet.dds_profile import (
    MAX_PARTICIPANTS,
    segment_bytes,
    with_profile,
    write_profile,
    write_udp_profile,
)
from bob_sim.ros.fleet.domain import DomainLease, fleet_environment
from bob_sim.ros.fleet.exits import UNHEARD, ExitLog, process_of
from bob_sim.ros.fleet.files import node_parameters, write_fleet_inputs
from bob_sim.ros.fleet.processes import SPAWN_GAP_S, Child, default_spawn_gap, kill, respawn, spawn, stop_all
from bob_sim.ros.world_node.settings import WorldSettings, check_fleet
from bob_sim.scenario import Scenario
from bob_sim.scenario.shortcuts import add_scenario_options, scenario_from
from bob_sim.version import code_version

DEFAULT_STEPS = 2000
# Measured here (README, "The fleet"): with one process per buoy, 50 buoys took 12 s to discover each
# other and in about one run in three a pair never matched; 10 agent nodes per process discovered in
# about 1 s every time and ran 45% faster. So small fleets get a process per buoy, larger ones groups.
SOLO_UP_TO = 10
GROUP_SIZE = 10
WORLD_REPORT_GRACE_S = 30.0  # beyond the start-up timeout, by which the world must have reported either way
# A start-up process none of whose nodes is ready after this long (or a quarter of the start-up timeout, if
# less) while most nodes are is killed and started again, once: seen here, an agent host that spun but never
# heard the world's probes. (A process waiting for an unborn port is started again sooner: respawn_blocked.)
STALLED_AFTER_S = 30.0
RECORDER_DRAIN_S = 10.0  # how long a completed run waits for the recorder to take the last messages


TRANSPORTS = ("profile", "builtin-shm")
HOSTS = ("single", "netns")


class Stop(Exception):
    """Ctrl-C or SIGTERM reached the orchestrator."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bob-fleet", description="Run the BoB fleet as ROS 2 processes.")
    add_scenario_options(parser)
    parser.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    parser.add_argument("--rate", type=float, default=10.0, metavar="HZ", help="realtime: steps per second")
    parser.add_argument("--domain-id", type=int, metavar="ID", help="ROS domain id (default: a free one)")
    parser.add_argument(
        "--namespace", default="", metavar="NS",
        help="run every node and topic under /NS (e.g. fleet_a: /fleet_a/clock, /fleet_a/bob_0/pose); with "
        "--domain-id, fleets in distinct namespaces share that domain",
    )  # fmt: skip
    parser.add_argument("--timeout", type=float, default=5.0, metavar="S", help="silence before a node is dead")
    parser.add_argument(
        "--startup-timeout", type=float, default=120.0, metavar="S", help="time for every node to be ready (s)"
    )
    parser.add_argument(
        "--agents-per-process", type=int, default=0, metavar="M",
        help=f"agent nodes per process (default: 1 up to {SOLO_UP_TO} buoys, else {GROUP_SIZE})",
    )  # fmt: skip
    parser.add_argument("--restart", action="store_true", help="restart agent processes that die (empty memory)")
    parser.add_argument(
        "--max-restarts", type=int, default=3, metavar="R", help="restarts per agent process (default: 3)"
    )
    parser.add_argument(
        "--transport", choices=TRANSPORTS, default="profile",
        help="profile (default): a Fast DDS profile per process (participant id, SHM segment sized from the "
        "fleet); builtin-shm: FASTDDS_BUILTIN_TRANSPORTS=SHM (default 512 KiB segment, probed ids), to compare",
    )  # fmt: skip
    parser.add_argument(
        "--hosts", choices=HOSTS, default="single",
        help="single (default): every process on this host, over shared memory; netns: a rehearsal of buoys "
        "at sea, each agent process on a host of its own (a network namespace; needs root), the world, "
        "targets and metrics on one more, UDP only with discovery by initial peers",
    )  # fmt: skip
    parser.add_argument(
        "--spawn-gap", type=float, metavar="S",
        help=f"seconds between two process starts (default: 0 with the per-process profiles, whose explicit "
        f"participant ids leave nothing to race on; {SPAWN_GAP_S} with --transport builtin-shm)",
    )  # fmt: skip
    parser.add_argument(
        "--tolerate-lost", action="store_true",
        help="accept a run in which nodes were lost while their processes were alive (default: exit 1)",
    )  # fmt: skip
    parser.add_argument("--record-trajectory", action="store_true", help="save every step's positions")
    parser.add_argument("--record", action="store_true", help="record the run as a rosbag2 bag in <run>/bag")
    parser.add_argument("--out", type=Path, metavar="DIR", help="run directory (default: results/fleet-<time>)")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    options.add_options(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.namespace = topics.fleet_namespace(args.namespace)
        if args.steps is None:
            args.steps = DEFAULT_STEPS
        scenario = check_fleet(scenario_from(args))
        options_checked(args)
        options.check_options(args)
        if args.spawn_gap is not None and not 0.0 <= args.spawn_gap <= 10.0:
            raise ParameterError("--spawn-gap", args.spawn_gap, "seconds in [0, 10]")
        if args.max_restarts < 0:
            raise ParameterError("--max-restarts", args.max_restarts, "an integer >= 0")
        if args.agents_per_process < 0:
            raise ParameterError("--agents-per-process", args.agents_per_process, "an integer >= 0 (0: automatic)")
        check_process_count(scenario, args)
        check_hosts(args)
        if args.record and args.out is not None and (args.out / "bag").exists():
            raise ParameterError("--out", str(args.out), "a run directory without a bag/ (--record never overwrites)")
        lease = DomainLease(args.domain_id, args.namespace)
        participants = lease.participant_ids(len(process_names(scenario, args)), MAX_PARTICIPANTS)
    except ParameterError as error:
        print(f"bob-fleet: error: {error}", file=sys.stderr)
        return 2
    try:
        return FleetRun(scenario, args, lease.domain_id, participants, lease).run()
    finally:
        lease.release()


def options_checked(args: argparse.Namespace) -> WorldSettings:
    """The world's settings from the options, checked by their declared facts (errors name the option)."""
    try:
        return WorldSettings(
            mode=args.mode,
            rate=args.rate,
            timeout=args.timeout,
            startup_timeout=args.startup_timeout,
            record_trajectory=args.record_trajectory,
        )
    except ParameterError as error:
        raise ParameterError("--" + error.name.replace("_", "-"), error.value, error.allowed) from None


def agent_groups(agents: int, per: int) -> list[list[int]]:
    """The buoy indices of each agent process (`per` of them each; 0: automatic)."""
    per = per or (1 if agents <= SOLO_UP_TO else GROUP_SIZE)
    return [list(range(s, min(s + per, agents))) for s in range(0, agents, per)]


def group_name(ids: list[int]) -> str:
    """The process name of an agent group: bob_<i> for one buoy, agents_<first>-<last> for several."""
    return f"bob_{ids[0]}" if len(ids) == 1 else f"agents_{ids[0]}-{ids[-1]}"


def process_names(scenario: Scenario, args: argparse.Namespace) -> list[str]:
    """The run's processes in spawn order (a process's participant id is its index here)."""
    viewers = ["view"] * (args.view is not None) + ["markers"] * options.wants_markers(args)
    targets = [f"target_{m}" for m in range(scenario.target_count)]
    agents = [group_name(ids) for ids in agent_groups(scenario.agents, args.agents_per_process)]
    return ["world", "metrics", *viewers, *targets, *agents] + ["recorder"] * args.record


def check_process_count(scenario: Scenario, args: argparse.Namespace) -> None:
    """ParameterError if the run would have more processes than a domain has participant ids."""
    count = len(process_names(scenario, args))
    if count > MAX_PARTICIPANTS:
        raise ParameterError(
            "--agents-per-process", args.agents_per_process,
            f"a grouping that gives at most {MAX_PARTICIPANTS} processes (this run would have {count})",
        )  # fmt: skip


def check_hosts(args: argparse.Namespace) -> None:
    """ParameterError if --hosts netns cannot run here or with the other options."""
    if args.hosts != "netns":
        return
    netns.check_available()
    if args.transport != "profile":
        raise ParameterError("--transport", args.transport, "profile with --hosts netns (UDP between hosts)")
    if args.view is not None:
        raise ParameterError("--view", args.view, "not given with --hosts netns (the page would be inside a namespace)")


def spawn_gap(args: argparse.Namespace) -> float:
    """--spawn-gap, or its default: none where every process has its participant id (the profiles)."""
    if args.spawn_gap is not None:
        return args.spawn_gap
    return default_spawn_gap(explicit_ids=args.transport != "builtin-shm")


class FleetRun:
    def __init__(
        self,
        scenario: Scenario,
        args: argparse.Namespace,
        domain_id: int,
        participants: list[int] | None = None,
        lease: DomainLease | None = None,
    ) -> None:
        """`participants`: the DDS participant id of each process, in spawn order (default 0, 1, ...);
        `lease`: the domain's lease, which gives a process started again a fresh id (without it, its own)."""
        self.scenario, self.args, self.domain_id, self.lease = scenario, args, domain_id, lease
        self.fleet = topics.fleet_namespace(args.namespace)
        self.settings = options_checked(args)
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        self.dir = (args.out or Path("results") / f"fleet-{stamp}-d{domain_id}").resolve()
        self.groups = agent_groups(scenario.agents, args.agents_per_process)
        self.events: queue.Queue = queue.Queue()
        self.children: list[Child] = []
        self.world_done: dict | None = None
        self.metrics_done: dict | None = None
        self.metrics_progress: dict = {}
        self.world_progress: dict = {}
        self.dead: list[dict] = []
        self.exit_log = ExitLog()
        self.restarts: list[dict] = []
        self.startup_respawns: list[dict] = []  # processes killed and started again at start-up
        self.started = time.monotonic()
        self.killed: list[str] = []  # processes SIGKILLed at the teardown, SIGTERM not having stopped them
        self.failure: str | None = None
        self.ready = False  # the world reported every node ready
        self.recorder: Child | None = None
        self.view_url: str | None = None
        names = process_names(scenario, args)
        self.participant_ids = dict(zip(names, participants or range(len(names)), strict=True))
        self.gap = spawn_gap(args)
        self.network = netns.HostNetwork(len(self.groups)) if args.hosts == "netns" else None
        self.host_of = {group_name(ids): f"buoy{k}" for k, ids in enumerate(self.groups, start=1)}
        self.namespaces_cleaned: list[str] = []

    # ---- processes ----

    def env_for(self, name: str, agents: int = 0) -> dict[str, str]:
        """The environment of process `name`: its own DDS profile, with its participant id."""
        if self.args.transport == "builtin-shm":
            return fleet_environment(self.domain_id)
        participant = self.participant_ids[name]
        if self.network is not None:
            peers = [(self.address_of(other), i) for other, i in self.participant_ids.items() if other != name]
            address = self.address_of(name)
            profile = write_udp_profile(self.dir / "dds", name, participant, self.domain_id, address, peers)
            return with_profile(fleet_environment(self.domain_id), profile)
        segment = segment_bytes(name, self.scenario.agents, self.scenario.target_count, agents)
        profile = write_profile(self.dir / "dds", name, participant, segment)
        return with_profile(fleet_environment(self.domain_id), profile)

    def address_of(self, name: str) -> str:
        """The address of the host process `name` runs on (--hosts netns)."""
        return self.network.hosts[self.host_of.get(name, netns.SHORE)].address

    def on_host(self, name: str, command: list[str]) -> list[str]:
        """`command` as run on process `name`'s host (inside its namespace with --hosts netns)."""
        if self.network is None:
            return command
        return self.network.command_on(self.host_of.get(name, netns.SHORE), command)

    def start(self, params: Path) -> None:
        py, logs, fleet = sys.executable, self.dir / "logs", self.fleet
        remaps = topics.remap_arguments(fleet)
        at_root = [*remaps, *(["-r", f"__ns:={fleet}"] if fleet else [])]  # the nodes at the fleet's root
        ros = ["--ros-args", "--params-file", str(params), *remaps]
        root = ["--ros-args", "--params-file", str(params), *at_root]
        world, metrics = [py, "-m", "bob_sim.ros.world_node.node", *root], [py, "-m", "bob_metrics.ros.node", *root]
        self.world = spawn("world", self.on_host("world", world), self.env_for("world"), logs, self.events, self.gap)
        self.metrics = spawn(
            "metrics", self.on_host("metrics", metrics), self.env_for("metrics"), logs, self.events, self.gap
        )
        self.children += [self.world, self.metrics]
        self.children += options.spawn_viewers(
            self.args, self.dir / "scenario.yaml", self.env_for, logs, self.events, self.on_host, at_root
        )
        for m in range(self.scenario.target_count):
            ns = ["-r", f"__ns:={topics.target_namespace(m, fleet)}"]
            name = f"target_{m}"
            command = self.on_host(name, [py, "-m", "bob_target.ros.node", *ros, *ns])
            self.children.append(spawn(name, command, self.env_for(name), logs, None, self.gap))
        for ids in self.groups:
            name = group_name(ids)
            if len(ids) == 1:
                command = [py, "-m", "bob_agent.ros.node", *ros, "-r", f"__ns:={topics.buoy_namespace(ids[0], fleet)}"]
            else:
                host = ["--ids", ",".join(map(str, ids))] + ["--namespace", fleet] * bool(fleet)
                command = [py, "-m", "bob_sim.ros.fleet.agent_host", *host, *ros]
            child = spawn(name, self.on_host(name, command), self.env_for(name, len(ids)), logs, None, self.gap)
            child.ids = ids
            self.children.append(child)
        if self.args.record:
            command = self.on_host("recorder", [py, "-m", "bob_sim.ros.recorder.node", *root])
            self.recorder = spawn("recorder", command, self.env_for("recorder"), logs, None, self.gap)
            self.children.append(self.recorder)

    def run(self) -> int:
        recorder = options.recorder_parameters(self.args)
        nodes = node_parameters(self.scenario, self.settings, self.dir, self.args.record, recorder, self.fleet)
        params = write_fleet_inputs(self.scenario, self.dir, nodes)
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}

        def on_signal(signum, _frame):
            raise Stop(signal.Signals(signum).name)

        for sig in previous:
            signal.signal(sig, on_signal)
        self.started = time.monotonic()
        interrupted = None
        self.shm_cleaned = shm_files.clean_stale() + shm_files.clean_unborn_ports()  # what dead runs left
        self.namespaces_cleaned = netns.clean_stale()  # and the namespaces of dead --hosts netns runs
        try:
            if self.network is not None:
                self.network.create()
            self.start(params)
            self.monitor()
        except Stop as stop:
            interrupted = str(stop)
        except netns.HostNetworkError as error:
            self.failure = f"host network not made: {error}"
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            self.finish_children()
            shm_files.clean_stale(own=True)
            shm_files.clean_unborn_ports()  # and the unborn ports the teardown may have left
            if self.network is not None:
                self.network.remove()
        result = self.result(time.monotonic() - self.started, interrupted)
        (self.dir / "run.json").write_text(json.dumps(result, indent=2) + "\n")
        if self.args.json:
            print(json.dumps({k: v for k, v in result.items() if k != "series"}))
        else:
            self.print_summary(result)
        if interrupted:
            return 130
        return 0 if result["ok"] else 1

    def monitor(self) -> None:
        last_line, report_by = 0.0, time.monotonic() + self.settings.startup_timeout + WORLD_REPORT_GRACE_S
        last_unblock = 0.0
        while True:
            if not self.ready and time.monotonic() - last_unblock > 1.0:
                last_unblock = time.monotonic()
                self.respawn_blocked()
            world, metrics = self.world, self.metrics
            self.exit_log.note(self.children)
            try:
                name, line = self.events.get(timeout=0.2)
                self.handle(name, line)
            except queue.Empty:
                pass
            if self.world_done is not None and not self.world_done.get("ok"):
                if self.failure is None:  # not a failed start-up: the world node itself stopped (an error)
                    step = self.world_done.get("steps", 0)
                    self.failure = f"world node stopped at step {step} before the end (see {world.log})"
                return
            if self.world_done is not None and (self.metrics_done is not None or not metrics.alive()):
                return
            if self.world_done is not None and time.monotonic() - self.world_done["_at"] > 15.0:
                self.failure = "metrics node did not finish after the world"
                return
            if not world.alive() and self.world_done is None and self.events.empty():
                self.failure = f"world process exited with status {world.process.returncode} (see {world.log})"
                return
            if not metrics.alive() and self.metrics_done is None and self.events.empty():
                self.failure = f"metrics process exited with status {metrics.process.returncode} (see {metrics.log})"
                return
            if not self.ready and self.failure is None and time.monotonic() > report_by:
                within = f"{self.settings.startup_timeout:g} s + {WORLD_REPORT_GRACE_S:g} s"
                self.failure = (
                    f"the world reported neither ready nor a failed start-up within the start-up timeout "
                    f"{within} (stuck in DDS start-up? see {world.log})"
                )
                return
            if self.recorder_lost():
                return
            if self.args.restart and self.world_done is None:
                self.restart_dead_agents()
            if time.monotonic() - last_line > (0.5 if sys.stderr.isatty() else 10.0):
                last_line = time.monotonic()
                self.show_progress()

    def recorder_lost(self) -> bool:
        """A recorder that exits before the first step would leave the world waiting for it: fail."""
        if self.recorder is None or self.recorder.alive() or self.world_progress or self.world_done is not None:
            return False
        self.failure = f"recorder exited with status {self.recorder.process.returncode} (see {self.recorder.log})"
        return True

    def restart_dead_agents(self) -> None:
        """Respawn agent processes that exited, up to --max-restarts each; their buoys rejoin with empty memory."""
        for index, child in enumerate(self.children):
            if not child.ids or child.alive():
                continue
            attempt = 1 + sum(r["process"] == child.name for r in self.restarts)
            if attempt > self.args.max_restarts:
                continue
            self.exit_log.note([child])  # before its replacement hides it
            self.children[index] = respawn(child, f"restart{attempt}")
            step = self.world_progress.get("step", 0)
            self.restarts.append({"process": child.name, "attempt": attempt, "exit_status": child.process.returncode,
                                  "step": step})  # fmt: skip
            if not self.args.json:
                print(f"bob-fleet: {child.name} exited ({child.process.returncode}); restarted", file=sys.stderr)

    def respawn_blocked(self) -> None:
        """Kill every process waiting for an unborn port (whose creator died before sizing it), remove the
        port, and start the processes again, once each; several wait for one port when it is the lowest
        free one of the ports from 7000 up that every run's participants share."""
        done = self.respawned()
        blocked = [c for c in self.children if c.name not in done and shm_files.blocked_port(c.pid)]
        if not blocked:
            return
        for child in blocked:
            kill(child)
        shm_files.clean_unborn_ports()
        for child in blocked:
            self.replace(child, "blocked on an unborn port")

    def respawned(self) -> set[str]:
        return {r["process"] for r in self.startup_respawns}

    def replace(self, child: Child, reason: str) -> None:
        """Start a killed start-up process again in its place, with a fresh participant id, and note it."""
        again = respawn(child, "startup-respawn", self.events, self.fresh_environment(child))
        self.children[self.children.index(child)] = again
        if child is self.world:
            self.world = again
        elif child is self.metrics:
            self.metrics = again
        elif child is self.recorder:
            self.recorder = again
        elapsed = time.monotonic() - self.started
        participant = self.participant_ids[child.name]
        self.startup_respawns.append(
            {"process": child.name, "after_s": round(elapsed, 1), "reason": reason, "participant": participant}
        )
        if not self.args.json:
            print(f"bob-fleet: {child.name} {reason} after {elapsed:.0f} s; started again", file=sys.stderr)

    def fresh_environment(self, child: Child) -> dict[str, str] | None:
        """The environment of a process started again: its profile with a participant id no process of the
        run has had (whatever stalled it may lie in the shared-memory ports of its old id); None (its old
        environment) where ids are probed, or peers know it by its id (--hosts netns), or none is left."""
        if self.lease is None or self.args.transport == "builtin-shm" or self.network is not None:
            return None
        participant = self.lease.spare_participant_id(MAX_PARTICIPANTS)
        if participant is None:
            return None
        self.participant_ids[child.name] = participant
        return self.env_for(child.name, len(child.ids))

    def respawn_stalled(self, elapsed: float, missing: list[str]) -> None:
        """Kill and start again, once, each process none of whose nodes is ready after STALLED_AFTER_S
        of start-up while most nodes are (the replacement proves itself to the world the same way)."""
        nodes = self.scenario.agents + self.scenario.target_count
        if elapsed < min(STALLED_AFTER_S, self.settings.startup_timeout / 4) or len(missing) > nodes / 2:
            return
        done = self.respawned()
        for child in list(self.children):
            hosted = [topics.buoy_name(i) for i in child.ids] if child.ids else [child.name]
            if child.name in done or not set(hosted) <= set(missing):
                continue
            kill(child)
            self.replace(child, "not ready")

    def handle(self, source: str, line: str | None) -> None:
        """One stdout line of the world or the metrics node (see bob_interfaces.events)."""
        parsed = events.parse(line) if line else None
        if parsed is None:
            return
        kind, event = parsed
        if kind is Event.PROGRESS:
            self.world_progress = event
        elif kind is Event.METRICS:
            self.metrics_progress = event
        elif kind is Event.DEAD:
            self.exit_log.note(self.children)
            self.dead.append({"node": event["node"], "step": event["step"], **self.cause_of(event["node"])})
            if not self.args.json:
                cause = self.dead[-1]["cause"]
                print(f"bob-fleet: {event['node']} dead at step {event['step']} ({cause})", file=sys.stderr)
        elif kind is Event.READY:
            self.ready = True
            shm_files.register(child.pid for child in self.children)
            self.announce(event["startup_s"])
        elif kind is Event.REJOINED:
            shm_files.register(child.pid for child in self.children)  # a restarted process's files
            if not self.args.json:
                print(f"bob-fleet: {event['node']} rejoined at step {event['step']}", file=sys.stderr)
        elif kind is Event.WAITING:
            self.respawn_stalled(event["elapsed_s"], event["missing"])
        elif kind is Event.STARTUP_FAILED:
            missing = event["missing"] or [f"subscribers of {t}" for t in event["unmatched"]]
            self.failure = f"not ready in time: {', '.join(missing[:10])}" + (" ..." if len(missing) > 10 else "")
        elif kind is Event.DONE:
            self.world_done = {**event, "_at": time.monotonic()}
        elif kind is Event.METRICS_DONE:
            self.metrics_done = event
        elif kind is Event.VIEW:
            self.view_url = event["url"]
            if not self.args.json:
                print(f"bob-fleet: live view on {self.view_url}", file=sys.stderr)

    def cause_of(self, node: str) -> dict[str, object]:
        """Why `node`, just declared dead, went silent (see bob_sim.ros.fleet.exits)."""
        return self.exit_log.cause(node, process_of(node, {child.name: child.ids for child in self.children}))

    def announce(self, startup_s: float) -> None:
        """Write fleet.json (domain, processes, how to watch) and tell the user the fleet is up."""
        beacon = f"{topics.buoy_namespace(0, self.fleet)}/{topics.BEACON}"
        watch = f"ROS_DOMAIN_ID={self.domain_id} FASTDDS_BUILTIN_TRANSPORTS=SHM ros2 topic echo {beacon}"
        if self.network is not None:
            watch = self.watch_across_hosts()
        info = {
            "domain_id": self.domain_id,
            "namespace": self.fleet,
            "startup_s": startup_s,
            "watch": watch,
            "processes": {
                child.name: {"pid": child.pid, "buoys": child.ids}
                | ({"host": self.host_of.get(child.name, netns.SHORE)} if self.network else {})
                for child in self.children
            },
        }
        if self.network is not None:
            info["hosts"] = self.network.describe()
        (self.dir / "fleet.json").write_text(json.dumps(info, indent=2) + "\n")
        if not self.args.json:
            print(f"bob-fleet: {len(self.children)} processes ready after {startup_s:.1f} s "
                  f"in {self.dir}; watch with:\n  {watch}", file=sys.stderr)  # fmt: skip

    def watch_across_hosts(self) -> str:
        """The command to watch a --hosts netns run: from the shore host, with a profile of its own (the
        participant id after the fleet's, the fleet's processes as initial peers)."""
        watcher = len(self.participant_ids)
        if watcher >= MAX_PARTICIPANTS:
            return f"(no participant id left for a watcher: the run has {watcher} processes)"
        peers = [(self.address_of(name), i) for name, i in self.participant_ids.items()]
        profile = write_udp_profile(
            self.dir / "dds", "watch", watcher, self.domain_id, self.address_of("world"), peers
        )  # fmt: skip
        shore = self.network.hosts[netns.SHORE].namespace
        return (
            f"ip netns exec {shore} env ROS_DOMAIN_ID={self.domain_id} FASTRTPS_DEFAULT_PROFILES_FILE={profile} "
            f"ros2 topic echo {topics.buoy_namespace(0, self.fleet)}/{topics.BEACON}"
        )

    def show_progress(self) -> None:
        if self.args.json:
            return
        w, m = self.world_progress, self.metrics_progress
        if not w:
            return
        line = (
            f"step {w.get('step', 0)}/{self.scenario.run.steps}  {w.get('steps_per_second', 0):.1f} steps/s  "
            f"Xi {m.get('xi', 0):.4f}  Theta {m.get('theta', 0):.4f}  dead {len(self.dead)}"
        )
        end = "\r" if sys.stderr.isatty() else "\n"
        print(line, end=end, file=sys.stderr, flush=True)

    def finish_children(self) -> None:
        self.cpu = {child.name: child.cpu_seconds() for child in self.children}
        recorder = [self.recorder] if self.recorder else []
        if recorder and self.failure is None and self.world_done and self.world_done.get("ok"):
            # A completed run: the recorder closes the bag by itself once the last step is in.
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.recorder.process.wait(timeout=RECORDER_DRAIN_S)
        shm_files.register(child.pid for child in self.children)  # also a failed start-up's files, for clean_stale
        if not self.ready:  # evidence of what a failed start-up waited for, before the teardown changes it
            pids = {child.name: child.pid for child in self.children}
            (self.dir / "startup-shm.json").write_text(json.dumps(shm_files.snapshot(pids), indent=1) + "\n")
        # The recorder goes last, so it keeps recording until every other node has stopped.
        self.killed = stop_all([c for c in self.children if c is not self.recorder]) + stop_all(recorder)
        if self.killed and not self.args.json:
            print(f"bob-fleet: killed after the grace period: {', '.join(self.killed)}", file=sys.stderr)

    def result(self, elapsed: float, interrupted: str | None) -> dict:
        # A dead world or metrics node wrote no summary: fall back on the last progress it reported.
        metrics = _read_json(self.dir / "metrics.json") or {
            k: v for k, v in self.metrics_progress.items() if k in ("xi", "theta")
        }
        world = _read_json(self.dir / "world.json") or {k: v for k, v in (self.world_done or {}).items() if k != "_at"}
        world = world or {k: v for k, v in self.world_progress.items() if k == "steps_per_second"} | {
            "steps": self.world_progress.get("step", 0)
        }
        ok = self.failure is None and interrupted is None and bool(world.get("ok")) and bool(metrics.get("complete"))
        record = {
            "ok": ok,
            "xi": metrics.get("xi"),
            "theta": metrics.get("theta"),
            "steps": world.get("steps", 0),
            "steps_requested": self.scenario.run.steps,
            "seed": self.scenario.run.seed,
            "mode": self.args.mode,
            "steps_per_second": world.get("steps_per_second"),
            "dead_nodes": self.dead_nodes(world),
            "rejoined_nodes": world.get("rejoined_nodes", []),
            "restarts": self.restarts,
            "startup_respawns": self.startup_respawns,
            "killed_at_teardown": self.killed,
            "rejected": {
                "world": world.get("rejected", {}),
                "metrics": metrics.get("rejected", {}),
                "agents": metrics.get("agents_rejected", {}),
                "targets": metrics.get("targets_rejected", {}),
            },
            "startup_s": world.get("startup_s"),
            "elapsed_s": elapsed,
            "domain_id": self.domain_id,
            "namespace": self.fleet,
            "processes": len(self.children),
            "shm_files_cleaned": len(self.shm_cleaned),
            "hosts": self.args.hosts,
            "namespaces_cleaned": self.namespaces_cleaned,
            "agents_per_process": max(len(g) for g in self.groups),
            "spawn_gap_s": self.gap,
            "failure": self.failure or (f"interrupted by {interrupted}" if interrupted else None),
            "config": self.scenario.to_dict(),
            "version": code_version(),
            "run_dir": str(self.dir),
            "view_url": self.view_url,
            "series": metrics.get("series"),
        }
        lost = [d for d in record["dead_nodes"] if d["cause"] == UNHEARD]
        record["lost_nodes"] = list(dict.fromkeys(d["node"] for d in lost))
        if lost and record["ok"] and not self.args.tolerate_lost:
            names = ", ".join(f"{d['node']} @{d['step']}" for d in lost[:10]) + (" ..." if len(lost) > 10 else "")
            count = len(record["lost_nodes"])
            record["ok"] = False
            record["failure"] = (
                f"{count} node(s) lost while their processes were alive ({names}): the world could not hear "
                "them (--tolerate-lost accepts such a run)"
            )
        record["cpu_s"] = self.cpu_summary()
        if self.args.record:
            record["bag"] = self.bag_summary()
        for key in ("requested_rate", "max_lateness_s", "mean_lateness_s", "p95_lateness_s", "cost_ms_per_step"):
            if key in world:
                record[key] = world[key]
        return record

    def dead_nodes(self, world: dict) -> list[dict]:
        """The world's dead nodes, each with its cause ("exited" with the exit status, or "unheard")."""
        causes = {(d["node"], d["step"]): d for d in self.dead}
        return [
            {**d, **(causes.get((d["node"], d["step"])) or self.cause_of(d["node"]))}
            for d in world.get("dead_nodes", self.dead)
        ]

    def cpu_summary(self) -> dict:
        """CPU seconds of the world, the metrics node, the targets and the agents (also per agent node)."""
        cpu = {name: value or 0.0 for name, value in getattr(self, "cpu", {}).items()}
        agents = sum(value for name, value in cpu.items() if name.startswith(("bob_", "agents_")))
        return {
            "world": cpu.get("world", 0.0),
            "metrics": cpu.get("metrics", 0.0),
            "targets": sum(value for name, value in cpu.items() if name.startswith("target_")),
            "agents": agents,
            "per_agent_node": agents / self.scenario.agents,
        }

    def bag_summary(self) -> dict:
        """Where the bag is and what the recorder wrote into it (from its bob.json)."""
        info = _read_json(self.dir / "bag" / "bob.json")
        keys = ("closed", "complete", "steps", "messages", "cpu_s", "recording_cpu_s")
        return {"path": str(self.dir / "bag"), **{k: info[k] for k in keys if k in info}}

    def print_summary(self, result: dict) -> None:
        print(file=sys.stderr)
        status = "completed" if result["ok"] else f"FAILED: {result['failure']}"
        print(f"bob-fleet: {status}")
        xi = "n/a" if result["xi"] is None else f"{result['xi']:.4f}"
        theta = "n/a" if result["theta"] is None else f"{result['theta']:.4f}"
        rate = result["steps_per_second"] or 0.0
        print(f"  {result['steps']} steps in {result['mode']} mode, {rate:.1f} steps/s, seed {result['seed']}")
        print(f"  Xi = {xi}   Theta = {theta}")
        if "max_lateness_s" in result:
            print(f"  realtime at {result['requested_rate']} Hz: max lateness {result['max_lateness_s']:.3f} s, "
                  f"p95 {result['p95_lateness_s']:.3f} s, mean {result['mean_lateness_s']:.3f} s")  # fmt: skip
        if result.get("cost_ms_per_step"):
            cost = result["cost_ms_per_step"]
            agents = 1000 * result["cpu_s"]["agents"] / max(result["steps"], 1)
            print(
                f"  per step: world {cost['world']:.2f} ms, link layer {cost['link']:.2f} ms, waiting for the nodes "
                f"{cost['wait']:.2f} ms (agents' CPU {agents:.2f} ms, start-up included)"
            )
        exited = [d for d in result["dead_nodes"] if d["cause"] != UNHEARD]
        if exited:
            print(f"  dead nodes (process exited): {', '.join(d['node'] + ' @' + str(d['step']) for d in exited)}")
        if result["lost_nodes"]:
            lost = [d for d in result["dead_nodes"] if d["cause"] == UNHEARD]
            print(f"  LOST nodes (alive but unheard): {', '.join(d['node'] + ' @' + str(d['step']) for d in lost)}")
        if any(d["node"].startswith("target_") for d in result["dead_nodes"]):
            print("  warning: a target node died, so the target stood still from then on: Xi and Theta are "
                  "not those of the scenario")  # fmt: skip
        print(f"  results: {result['run_dir']}/run.json")
        if "bag" in result:
            print(f"  bag: {result['bag']['path']} ({result['bag'].get('messages', 'no')} messages)")


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return {}


if __name__ == "__main__":
    sys.exit(main())
