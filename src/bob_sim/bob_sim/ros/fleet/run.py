"""One fleet run: write its inputs, start its processes, follow what the world and metrics nodes report,
supervise, stop every process by group on completion, Ctrl-C or SIGTERM, and record the result.

The processes (bob_sim.ros.fleet.layout, .commands) each run in their own process group, placed on their
host with their DDS environment (.placement); supervision restarts or respawns them (.supervision); the
result goes to run.json (.record) and the user (.printing).
"""

import contextlib
import json
import queue
import signal
import subprocess
import time
from datetime import datetime
from pathlib import Path

from bob_sim.ros.fleet import commands, netns, reports, shm_files
from bob_sim.ros.fleet.domain import DomainLease
from bob_sim.ros.fleet.files import node_parameters, write_fleet_inputs
from bob_sim.ros.fleet.layout import plan
from bob_sim.ros.fleet.options import FleetOptions
from bob_sim.ros.fleet.placement import Placement
from bob_sim.ros.fleet.printing import Printer
from bob_sim.ros.fleet.processes import Child, spawn, stop_all
from bob_sim.ros.fleet.record import Heard, Teardown, result, write_fleet_info
from bob_sim.ros.fleet.supervision import Supervision
from bob_sim.scenario import Scenario

WORLD_REPORT_GRACE_S = 30.0  # beyond the start-up timeout, by which the world must have reported either way
RECORDER_DRAIN_S = 10.0  # how long a completed run waits for the recorder to take the last messages
METRICS_AFTER_WORLD_S = 15.0  # how long the metrics node may take to finish after the world


class Stop(Exception):
    """Ctrl-C or SIGTERM reached bob-fleet."""


def run_directory(options: FleetOptions, domain_id: int) -> Path:
    """--out, or results/fleet-<time>-d<domain>."""
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    return (options.out_dir or Path("results") / f"fleet-{stamp}-d{domain_id}").resolve()


class FleetRun:
    def __init__(
        self,
        scenario: Scenario,
        options: FleetOptions,
        domain_id: int,
        participants: list[int] | None = None,
        lease: DomainLease | None = None,
    ) -> None:
        """`participants`: the DDS participant id of each process, in spawn order (default 0, 1, ...);
        `lease`: the domain's lease, which gives a process started again a fresh id (without it, its own)."""
        self.scenario, self.options = scenario, options
        self.dir = run_directory(options, domain_id)
        self.processes = plan(scenario, options)
        self.placement = Placement(scenario, options, self.processes, self.dir, domain_id, participants, lease)
        self.printer = Printer(options.json)
        self.events: queue.Queue = queue.Queue()
        nodes = scenario.agents + scenario.target_count
        self.supervision = Supervision(options, nodes, self.placement, self.events, self.printer.say)
        self.heard = Heard()
        self.teardown = Teardown()

    @property
    def children(self) -> list[Child]:
        return self.supervision.children

    @property
    def world(self) -> Child:
        return self.supervision.named("world")

    @property
    def metrics(self) -> Child:
        return self.supervision.named("metrics")

    @property
    def recorder(self) -> Child | None:
        return self.supervision.named("recorder")

    def start(self, params: Path) -> None:
        """Spawn every process in order, each in its own process group."""
        logs, scenario_file = self.dir / "logs", self.dir / "scenario.yaml"
        for process in self.processes:
            command = commands.command(process, self.options, params, scenario_file)
            command = self.placement.on_host(process.name, command)
            env = self.placement.env_for(process.name, len(process.buoys))
            events = self.events if process.kind in commands.PIPED else None
            child = spawn(process.name, command, env, logs, events, self.options.spawn_gap_s)
            child.ids = process.buoys
            self.children.append(child)

    def run(self) -> int:
        nodes = node_parameters(
            self.scenario, self.options.world_settings(), self.dir, self.options.record,
            self.options.recorder_parameters(), self.options.namespace,
        )  # fmt: skip
        params = write_fleet_inputs(self.scenario, self.dir, nodes)
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}

        def on_signal(signum, _frame):
            raise Stop(signal.Signals(signum).name)

        for sig in previous:
            signal.signal(sig, on_signal)
        started = self.supervision.started = time.monotonic()
        interrupted = None
        self.teardown.shm_files = shm_files.clean_stale() + shm_files.clean_unborn_ports()  # what dead runs left
        self.teardown.namespaces = netns.clean_stale()  # and the namespaces of dead --hosts netns runs
        network = self.placement.network
        try:
            if network is not None:
                network.create()
            self.start(params)
            self.monitor()
        except Stop as stop:
            interrupted = str(stop)
        except netns.HostNetworkError as error:
            self.heard.failure = f"host network not made: {error}"
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            self.finish_children()
            shm_files.clean_stale(own=True)
            shm_files.clean_unborn_ports()  # and the unborn ports the teardown may have left
            if network is not None:
                network.remove()
        args = (self.placement, self.supervision, self.heard, self.teardown, time.monotonic() - started, interrupted)
        record = result(self.dir, self.scenario, self.options, *args)
        (self.dir / "run.json").write_text(json.dumps(record, indent=2) + "\n")
        self.printer.result(record)
        if interrupted:
            return 130
        return 0 if record["ok"] else 1

    def monitor(self) -> None:
        """Follow the run until it ends (or fails), supervising its processes."""
        heard, last_line, last_unblock = self.heard, 0.0, 0.0
        report_by = time.monotonic() + self.options.startup_timeout + WORLD_REPORT_GRACE_S
        while True:
            if not heard.ready and time.monotonic() - last_unblock > 1.0:
                last_unblock = time.monotonic()
                self.supervision.respawn_blocked()
            world, metrics = self.world, self.metrics
            self.supervision.note_exits()
            with contextlib.suppress(queue.Empty):
                self.handle(*self.events.get(timeout=0.2))
            if heard.world_done is not None and not heard.world_done.get("ok"):
                if heard.failure is None:  # not a failed start-up: the world node itself stopped (an error)
                    step = heard.world_done.get("steps", 0)
                    heard.failure = f"world node stopped at step {step} before the end (see {world.log})"
                return
            if heard.world_done is not None and (heard.metrics_done is not None or not metrics.alive()):
                return
            if heard.world_done is not None and time.monotonic() - heard.world_done_at > METRICS_AFTER_WORLD_S:
                heard.failure = "metrics node did not finish after the world"
                return
            if not world.alive() and heard.world_done is None and self.events.empty():
                heard.failure = f"world process exited with status {world.process.returncode} (see {world.log})"
                return
            if not metrics.alive() and heard.metrics_done is None and self.events.empty():
                heard.failure = f"metrics process exited with status {metrics.process.returncode} (see {metrics.log})"
                return
            if not heard.ready and heard.failure is None and time.monotonic() > report_by:
                within = f"{self.options.startup_timeout:g} s + {WORLD_REPORT_GRACE_S:g} s"
                heard.failure = (
                    f"the world reported neither ready nor a failed start-up within the start-up timeout "
                    f"{within} (stuck in DDS start-up? see {world.log})"
                )
                return
            if self.recorder_lost():
                return
            if self.options.restart and heard.world_done is None:
                self.supervision.restart_dead_agents(heard.world_progress.get("step", 0))
            if time.monotonic() - last_line > (0.5 if self.printer.on_terminal else 10.0):
                last_line = time.monotonic()
                dead = len(self.supervision.dead)
                self.printer.progress(heard.world_progress, heard.metrics_progress, self.scenario.run.steps, dead)

    def recorder_lost(self) -> bool:
        """A recorder that exits before the first step would leave the world waiting for it: fail."""
        recorder, heard = self.recorder, self.heard
        if recorder is None or recorder.alive() or heard.world_progress or heard.world_done is not None:
            return False
        heard.failure = f"recorder exited with status {recorder.process.returncode} (see {recorder.log})"
        return True

    def handle(self, source: str, line: str | None) -> None:
        """One stdout line of the world, the metrics or the view node (bob_sim.ros.fleet.reports)."""
        heard, say = self.heard, self.printer.say
        match reports.read(line):
            case reports.Progress(fields):
                heard.world_progress = fields
            case reports.MetricsProgress(fields):
                heard.metrics_progress = fields
            case reports.Dead(node, step):
                say(f"{node} dead at step {step} ({self.supervision.node_dead(node, step)['cause']})")
            case reports.Ready(startup_s):
                heard.ready = True
                shm_files.register(child.pid for child in self.children)
                watch = write_fleet_info(self.dir, self.placement, self.children, startup_s)
                ready = f"{len(self.children)} processes ready after {startup_s:.1f} s in {self.dir}"
                say(f"{ready}; watch with:\n  {watch}")
            case reports.Rejoined(node, step):
                shm_files.register(child.pid for child in self.children)  # a restarted process's files
                say(f"{node} rejoined at step {step}")
            case reports.Waiting(elapsed_s, missing):
                self.supervision.respawn_stalled(elapsed_s, missing)
            case reports.StartupFailed(missing, unmatched):
                missing = missing or [f"subscribers of {topic}" for topic in unmatched]
                heard.failure = f"not ready in time: {', '.join(missing[:10])}" + (" ..." if len(missing) > 10 else "")
            case reports.WorldDone(summary):
                heard.world_done, heard.world_done_at = summary, time.monotonic()
            case reports.MetricsDone(fields):
                heard.metrics_done = fields
            case reports.ViewUp(url):
                heard.view_url = url
                say(f"live view on {url}")

    def finish_children(self) -> None:
        """Stop every process by group (the recorder last, once it took the last step), noting CPU times."""
        self.teardown.cpu = {child.name: child.cpu_seconds() for child in self.children}
        recorder, world_done = self.recorder, self.heard.world_done
        if recorder and self.heard.failure is None and world_done and world_done.get("ok"):
            # A completed run: the recorder closes the bag by itself once the last step is in.
            with contextlib.suppress(subprocess.TimeoutExpired):
                recorder.process.wait(timeout=RECORDER_DRAIN_S)
        shm_files.register(child.pid for child in self.children)  # also a failed start-up's files, for clean_stale
        if not self.heard.ready:  # evidence of what a failed start-up waited for, before the teardown changes it
            pids = {child.name: child.pid for child in self.children}
            (self.dir / "startup-shm.json").write_text(json.dumps(shm_files.snapshot(pids), indent=1) + "\n")
        # The recorder goes last, so it keeps recording until every other node has stopped.
        others = [child for child in self.children if child is not recorder]
        self.teardown.killed = stop_all(others) + stop_all([recorder] if recorder else [])
        if self.teardown.killed:
            self.printer.say(f"killed after the grace period: {', '.join(self.teardown.killed)}")
