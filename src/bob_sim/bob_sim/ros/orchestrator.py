"""`bob-fleet`: spawn the world, metrics, target and agent nodes as processes and run a scenario.

The run gets its own ROS domain id (leased) and shared-memory-only transport; every node runs in its
own process group, and all are stopped by group on completion, Ctrl-C or SIGTERM. The world reports
readiness, progress, dead nodes and its summary as JSON lines; so does the metrics node.
"""

import argparse
import contextlib
import json
import math
import queue
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import yaml

from bob_interfaces import topics
from bob_interfaces.validation import ParameterError
from bob_sim.commands.scenario_args import add_scenario_options, scenario_from
from bob_sim.ros.domain import DomainLease, fleet_environment
from bob_sim.ros.processes import Child, respawn, spawn, stop_all
from bob_sim.scenario import Scenario
from bob_sim.version import code_version

DEFAULT_STEPS = 2000
# Measured here (README, "The fleet"): with one process per buoy, 50 buoys took 12 s to discover each
# other and in about one run in three a pair never matched; 10 agent nodes per process discovered in
# about 1 s every time and ran 45% faster. So small fleets get a process per buoy, larger ones groups.
SOLO_UP_TO = 10
GROUP_SIZE = 10
RECORDER_DRAIN_S = 10.0  # how long a completed run waits for the recorder to take the last messages


class Stop(Exception):
    """Ctrl-C or SIGTERM reached the orchestrator."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bob-fleet", description="Run the BoB fleet as ROS 2 processes.")
    add_scenario_options(parser)
    parser.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    parser.add_argument("--rate", type=float, default=10.0, metavar="HZ", help="realtime: steps per second")
    parser.add_argument("--domain-id", type=int, metavar="ID", help="ROS domain id (default: a free one)")
    parser.add_argument("--timeout", type=float, default=5.0, metavar="S", help="silence before a node is dead")
    parser.add_argument(
        "--agents-per-process", type=int, default=0, metavar="M",
        help=f"agent nodes per process (default: 1 up to {SOLO_UP_TO} buoys, else {GROUP_SIZE})",
    )  # fmt: skip
    parser.add_argument("--link-loss", type=float, default=0.0, metavar="P", help="beacon loss probability")
    parser.add_argument("--link-delay", type=int, default=0, metavar="D", help="beacon delay: up to D steps")
    parser.add_argument("--restart", action="store_true", help="restart agent processes that die (empty memory)")
    parser.add_argument(
        "--max-restarts", type=int, default=3, metavar="R", help="restarts per agent process (default: 3)"
    )
    parser.add_argument("--record-trajectory", action="store_true", help="save every step's positions")
    parser.add_argument("--record", action="store_true", help="record the run as a rosbag2 bag in <run>/bag")
    parser.add_argument("--out", type=Path, metavar="DIR", help="run directory (default: results/fleet-<time>)")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.steps is None:
            args.steps = DEFAULT_STEPS
        scenario = scenario_from(args)
        if not (args.rate > 0 and math.isfinite(args.rate)):
            raise ParameterError("--rate", args.rate, "a finite number > 0")
        if not (args.timeout > 0 and math.isfinite(args.timeout)):
            raise ParameterError("--timeout", args.timeout, "a finite number > 0")
        if not 0.0 <= args.link_loss < 1.0:
            raise ParameterError("--link-loss", args.link_loss, "a probability in [0, 1)")
        if not 0 <= args.link_delay <= 1000:
            raise ParameterError("--link-delay", args.link_delay, "an integer number of steps in [0, 1000]")
        if args.max_restarts < 0:
            raise ParameterError("--max-restarts", args.max_restarts, "an integer >= 0")
        if args.agents_per_process < 0:
            raise ParameterError("--agents-per-process", args.agents_per_process, "an integer >= 0 (0: automatic)")
        if args.record and args.out is not None and (args.out / "bag").exists():
            raise ParameterError("--out", str(args.out), "a run directory without a bag/ (--record never overwrites)")
        lease = DomainLease(args.domain_id)
    except ParameterError as error:
        print(f"bob-fleet: error: {error}", file=sys.stderr)
        return 2
    try:
        return FleetRun(scenario, args, lease.domain_id).run()
    finally:
        lease.release()


class FleetRun:
    def __init__(self, scenario: Scenario, args: argparse.Namespace, domain_id: int) -> None:
        self.scenario, self.args, self.domain_id = scenario, args, domain_id
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        self.dir = (args.out or Path("results") / f"fleet-{stamp}-d{domain_id}").resolve()
        per = args.agents_per_process or (1 if scenario.agents <= SOLO_UP_TO else GROUP_SIZE)
        self.groups = [list(range(s, min(s + per, scenario.agents))) for s in range(0, scenario.agents, per)]
        self.events: queue.Queue = queue.Queue()
        self.children: list[Child] = []
        self.world_done: dict | None = None
        self.metrics_done: dict | None = None
        self.metrics_progress: dict = {}
        self.world_progress: dict = {}
        self.dead: list[dict] = []
        self.restarts: list[dict] = []
        self.failure: str | None = None
        self.recorder: Child | None = None

    # ---- files ----

    def write_inputs(self) -> Path:
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "scenario.yaml").write_text(yaml.safe_dump(self.scenario.to_dict(), sort_keys=False))
        sc, params = self.scenario, {}
        world = {
            "scenario_file": str(self.dir / "scenario.yaml"),
            "mode": self.args.mode,
            "rate": float(self.args.rate),
            "timeout": float(self.args.timeout),
            "out_dir": str(self.dir),
            "record_trajectory": int(self.args.record_trajectory),
            "link_loss": float(self.args.link_loss),
            "link_delay": int(self.args.link_delay),
            "clock_reader": "recorder" if self.args.record else "",  # step 1 waits for the recorder
        }
        params["/world"] = world
        if self.args.record:
            bag = {"scenario_file": world["scenario_file"], "bag_dir": str(self.dir / "bag"), "version": code_version()}
            params["/recorder"] = bag
        params["/metrics"] = {
            "targets": sc.target_count,
            "sensing_radius": sc.world.sensing_radius,
            "steps": sc.run.steps,
            "window": sc.run.window,
            "out_file": str(self.dir / "metrics.json"),
            "agents": sc.agents,  # whose rejection counts it collects
        }
        for m in range(sc.target_count):
            target = {k: v for k, v in sc.to_dict()["targets"].items() if k != "count"}
            params[f"{topics.target_namespace(m)}/target"] = {
                "target_id": m, "seed": sc.run.seed, "arena": sc.world.arena, **target,
            }  # fmt: skip
        fleet = {"fleet_size": sc.agents, "arena": sc.world.arena, "use_sim_time": True}  # bad-input bounds, ROS time
        for i in range(sc.agents):
            agent = vars(sc.agent_params(i)).copy()
            params[f"{topics.buoy_namespace(i)}/agent"] = {"buoy_id": i, "seed": sc.run.seed, **agent, **fleet}
        path = self.dir / "params.yaml"
        as_ros = {name: {"ros__parameters": values} for name, values in params.items()}
        path.write_text(yaml.safe_dump(as_ros, sort_keys=False))
        return path

    # ---- processes ----

    def start(self, params: Path) -> None:
        env = fleet_environment(self.domain_id)
        py, logs = sys.executable, self.dir / "logs"
        ros = ["--ros-args", "--params-file", str(params)]
        self.children.append(spawn("world", [py, "-m", "bob_sim.ros.world_node", *ros], env, logs, self.events))
        self.children.append(spawn("metrics", [py, "-m", "bob_metrics.node", *ros], env, logs, self.events))
        for m in range(self.scenario.target_count):
            ns = ["-r", f"__ns:={topics.target_namespace(m)}"]
            self.children.append(spawn(f"target_{m}", [py, "-m", "bob_target.node", *ros, *ns], env, logs, None))
        for ids in self.groups:
            if len(ids) == 1:
                command = [py, "-m", "bob_agent.node", *ros, "-r", f"__ns:={topics.buoy_namespace(ids[0])}"]
                name = f"bob_{ids[0]}"
            else:
                command = [py, "-m", "bob_sim.ros.agent_host", "--ids", ",".join(map(str, ids)), *ros]
                name = f"agents_{ids[0]}-{ids[-1]}"
            child = spawn(name, command, env, logs, None)
            child.ids = ids
            self.children.append(child)
        if self.args.record:
            self.recorder = spawn("recorder", [py, "-m", "bob_sim.ros.recorder", *ros], env, logs, None)
            self.children.append(self.recorder)

    def run(self) -> int:
        params = self.write_inputs()
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}

        def on_signal(signum, _frame):
            raise Stop(signal.Signals(signum).name)

        for sig in previous:
            signal.signal(sig, on_signal)
        started = time.monotonic()
        interrupted = None
        try:
            self.start(params)
            self.monitor()
        except Stop as stop:
            interrupted = str(stop)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            self.finish_children()
        result = self.result(time.monotonic() - started, interrupted)
        (self.dir / "run.json").write_text(json.dumps(result, indent=2) + "\n")
        if self.args.json:
            print(json.dumps({k: v for k, v in result.items() if k != "series"}))
        else:
            self.print_summary(result)
        if interrupted:
            return 130
        return 0 if result["ok"] else 1

    def monitor(self) -> None:
        world = self.children[0]
        metrics = self.children[1]
        last_line = 0.0
        while True:
            try:
                name, line = self.events.get(timeout=0.2)
                self.handle(name, line)
            except queue.Empty:
                pass
            if self.world_done is not None and (
                self.metrics_done is not None or not metrics.alive() or not self.world_done.get("ok")
            ):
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
            self.children[index] = respawn(child, attempt)
            step = self.world_progress.get("step", 0)
            self.restarts.append({"process": child.name, "attempt": attempt, "exit_status": child.process.returncode,
                                  "step": step})  # fmt: skip
            if not self.args.json:
                print(f"bob-fleet: {child.name} exited ({child.process.returncode}); restarted", file=sys.stderr)

    def handle(self, source: str, line: str | None) -> None:
        if not line:
            return
        try:
            event = json.loads(line)
        except json.JSONDecodeError:
            return
        kind = event.get("event")
        if kind == "progress":
            self.world_progress = event
        elif kind == "metrics":
            self.metrics_progress = event
        elif kind == "dead":
            self.dead.append({"node": event["node"], "step": event["step"]})
        elif kind == "ready":
            self.announce(event["startup_s"])
        elif kind == "startup_failed":
            missing = event["missing"] or [f"subscribers of {t}" for t in event["unmatched"]]
            self.failure = f"not ready in time: {', '.join(missing[:10])}" + (" ..." if len(missing) > 10 else "")
        elif kind == "done":
            self.world_done = {**event, "_at": time.monotonic()}
        elif kind == "metrics_done":
            self.metrics_done = event

    def announce(self, startup_s: float) -> None:
        """Write fleet.json (domain, processes, how to watch) and tell the user the fleet is up."""
        watch = f"ROS_DOMAIN_ID={self.domain_id} FASTDDS_BUILTIN_TRANSPORTS=SHM ros2 topic echo /bob_0/beacon"
        info = {
            "domain_id": self.domain_id,
            "startup_s": startup_s,
            "watch": watch,
            "processes": {child.name: {"pid": child.pid, "buoys": child.ids} for child in self.children},
        }
        (self.dir / "fleet.json").write_text(json.dumps(info, indent=2) + "\n")
        if not self.args.json:
            print(f"bob-fleet: {len(self.children)} processes ready after {startup_s:.1f} s "
                  f"in {self.dir}; watch with:\n  {watch}", file=sys.stderr)  # fmt: skip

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
        # The recorder goes last, so it keeps recording until every other node has stopped.
        killed = stop_all([c for c in self.children if c is not self.recorder]) + stop_all(recorder)
        if killed and not self.args.json:
            print(f"bob-fleet: killed after the grace period: {', '.join(killed)}", file=sys.stderr)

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
            "dead_nodes": world.get("dead_nodes", self.dead),
            "rejoined_nodes": world.get("rejoined_nodes", []),
            "restarts": self.restarts,
            "link": {"loss": self.args.link_loss, "delay": self.args.link_delay},
            "rejected": {
                "world": world.get("rejected", {}),
                "metrics": metrics.get("rejected", {}),
                "agents": metrics.get("agents_rejected", {}),
            },
            "startup_s": world.get("startup_s"),
            "elapsed_s": elapsed,
            "domain_id": self.domain_id,
            "processes": len(self.children),
            "agents_per_process": max(len(g) for g in self.groups),
            "failure": self.failure or (f"interrupted by {interrupted}" if interrupted else None),
            "config": self.scenario.to_dict(),
            "version": code_version(),
            "run_dir": str(self.dir),
            "series": metrics.get("series"),
        }
        record["cpu_s"] = self.cpu_summary()
        if self.args.record:
            record["bag"] = self.bag_summary()
        for key in ("requested_rate", "max_lateness_s", "mean_lateness_s"):
            if key in world:
                record[key] = world[key]
        return record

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
                  f"mean {result['mean_lateness_s']:.3f} s")  # fmt: skip
        if result["dead_nodes"]:
            print(f"  dead nodes: {', '.join(d['node'] + ' @' + str(d['step']) for d in result['dead_nodes'])}")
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
