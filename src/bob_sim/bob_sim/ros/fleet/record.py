"""What a fleet run records: fleet.json once every node is ready (domain, processes, how to watch) and
run.json at the end (the result with the seed, the full configuration and the code version)."""

import json
from dataclasses import dataclass, field
from pathlib import Path

from bob_sim.ros.fleet.exits import UNHEARD
from bob_sim.ros.fleet.layout import agent_groups
from bob_sim.ros.fleet.options import FleetOptions
from bob_sim.ros.fleet.placement import Placement
from bob_sim.ros.fleet.processes import Child
from bob_sim.ros.fleet.supervision import Supervision
from bob_sim.scenario import Scenario
from bob_sim.version import code_version

WORLD_EXTRAS = ("requested_rate", "max_lateness_s", "mean_lateness_s", "p95_lateness_s", "cost_ms_per_step")


@dataclass
class Heard:
    """What the world and metrics nodes reported (bob_sim.ros.fleet.reports) and how the run went."""

    world_progress: dict = field(default_factory=dict)
    metrics_progress: dict = field(default_factory=dict)
    world_done: dict | None = None
    world_done_at: float = 0.0
    metrics_done: dict | None = None
    ready: bool = False  # the world reported every node ready
    failure: str | None = None
    view_url: str | None = None


@dataclass
class Teardown:
    """What the run cleaned and stopped: stale shared-memory files and namespaces of dead runs, the processes
    SIGKILLed at the end (SIGTERM not having stopped them), each process's CPU seconds."""

    shm_files: list[str] = field(default_factory=list)
    namespaces: list[str] = field(default_factory=list)
    killed: list[str] = field(default_factory=list)
    cpu: dict[str, float | None] = field(default_factory=dict)


def write_fleet_info(run_dir: Path, placement: Placement, children: list[Child], startup_s: float) -> str:
    """Write fleet.json (domain, processes, how to watch); the watch command."""
    watch = placement.watch_command()
    hosts = placement.network is not None
    info = {
        "domain_id": placement.domain_id,
        "namespace": placement.options.namespace,
        "startup_s": startup_s,
        "watch": watch,
        "processes": {
            child.name: {"pid": child.pid, "buoys": child.ids} | ({"host": placement.host(child.name)} if hosts else {})
            for child in children
        },
    }
    if hosts:
        info["hosts"] = placement.network.describe()
    (run_dir / "fleet.json").write_text(json.dumps(info, indent=2) + "\n")
    return watch


def result(
    run_dir: Path,
    scenario: Scenario,
    options: FleetOptions,
    placement: Placement,
    supervision: Supervision,
    heard: Heard,
    teardown: Teardown,
    elapsed: float,
    interrupted: str | None,
) -> dict:
    """run.json's record."""
    # A dead world or metrics node wrote no summary: fall back on the last progress it reported.
    metrics = read_json(run_dir / "metrics.json") or {
        k: v for k, v in heard.metrics_progress.items() if k in ("xi", "theta")
    }
    world = read_json(run_dir / "world.json") or dict(heard.world_done or {})
    world = world or {k: v for k, v in heard.world_progress.items() if k == "steps_per_second"} | {
        "steps": heard.world_progress.get("step", 0)
    }
    ok = heard.failure is None and interrupted is None and bool(world.get("ok")) and bool(metrics.get("complete"))
    record = {
        "ok": ok,
        "xi": metrics.get("xi"),
        "theta": metrics.get("theta"),
        "steps": world.get("steps", 0),
        "steps_requested": scenario.run.steps,
        "seed": scenario.run.seed,
        "mode": options.mode,
        "steps_per_second": world.get("steps_per_second"),
        "dead_nodes": supervision.dead_nodes(world),
        "rejoined_nodes": world.get("rejoined_nodes", []),
        "restarts": supervision.restarts,
        "startup_respawns": supervision.startup_respawns,
        "killed_at_teardown": teardown.killed,
        "rejected": {
            "world": world.get("rejected", {}),
            "metrics": metrics.get("rejected", {}),
            "agents": metrics.get("agents_rejected", {}),
            "targets": metrics.get("targets_rejected", {}),
        },
        "startup_s": world.get("startup_s"),
        "elapsed_s": elapsed,
        "domain_id": placement.domain_id,
        "namespace": options.namespace,
        "processes": len(supervision.children),
        "shm_files_cleaned": len(teardown.shm_files),
        "hosts": options.hosts,
        "drivers": options.drivers,
        "namespaces_cleaned": teardown.namespaces,
        "agents_per_process": max(len(ids) for ids in agent_groups(scenario.agents, options.agents_per_process)),
        "spawn_gap_s": options.spawn_gap_s,
        "failure": heard.failure or (f"interrupted by {interrupted}" if interrupted else None),
        "config": scenario.to_dict(),
        "version": code_version(),
        "run_dir": str(run_dir),
        "view_url": heard.view_url,
        "series": metrics.get("series"),
    }
    lost = [d for d in record["dead_nodes"] if d["cause"] == UNHEARD]
    record["lost_nodes"] = list(dict.fromkeys(d["node"] for d in lost))
    if lost and record["ok"] and not options.tolerate_lost:
        names = ", ".join(f"{d['node']} @{d['step']}" for d in lost[:10]) + (" ..." if len(lost) > 10 else "")
        record["ok"] = False
        record["failure"] = (
            f"{len(record['lost_nodes'])} node(s) lost while their processes were alive ({names}): the world "
            "could not hear them (--tolerate-lost accepts such a run)"
        )
    record["cpu_s"] = cpu_summary(teardown.cpu, scenario.agents)
    if options.record:
        record["bag"] = bag_summary(run_dir)
    record |= {key: world[key] for key in WORLD_EXTRAS if key in world}
    return record


def cpu_summary(cpu: dict[str, float | None], agents: int) -> dict:
    """CPU seconds of the world, the metrics node, the targets and the agents (also per agent node)."""
    cpu = {name: value or 0.0 for name, value in cpu.items()}
    on_agents = sum(value for name, value in cpu.items() if name.startswith(("bob_", "agents_")))
    return {
        "world": cpu.get("world", 0.0),
        "metrics": cpu.get("metrics", 0.0),
        "targets": sum(value for name, value in cpu.items() if name.startswith("target_")),
        "agents": on_agents,
        "per_agent_node": on_agents / agents,
    }


def bag_summary(run_dir: Path) -> dict:
    """Where the bag is and what the recorder wrote into it (from its bob.json)."""
    info = read_json(run_dir / "bag" / "bob.json")
    keys = ("closed", "complete", "steps", "messages", "cpu_s", "recording_cpu_s")
    return {"path": str(run_dir / "bag"), **{k: info[k] for k in keys if k in info}}


def read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return {}
