"""Benchmark of the ROS 2 fleet: lockstep steps/s at N = 50, 100, 200 (10 agents per process) and
realtime 10 Hz at N = 100 (95th-percentile lateness), each with the per-step cost split (world, link
layer, waiting for the nodes, agents' CPU), against the old transport (FASTDDS_BUILTIN_TRANSPORTS=SHM:
Fast DDS's default 512 KiB segment, probed participant ids) in the same command.

    .venv/bin/python scripts/bench_fleet.py [--steps 200] [--old-steps 60] [--sizes 50,100,200] [--json]

Each configuration is one `bob-fleet --json` run of the evasive preset (15 fast of 50, the same share
of other sizes, k = 14). Lockstep at N = 200 is also checked against the batch engine (Xi and Theta
equal). The machine's load (`uptime`) is printed with the figures: they are only as quiet as it is.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import load_scenario


def fleet(out: Path, *args: str) -> dict:
    command = [sys.executable, "-m", "bob_sim.ros.fleet.cli", *args, "--out", str(out), "--json"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=3600)
    if not done.stdout.strip():
        raise SystemExit(f"bob-fleet {' '.join(args)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def size_args(n: int, steps: int) -> list[str]:
    return ["--agents", str(n), "--fast", str(round(n * 15 / 50)), "--k", str(min(14, n - 1)), "--steps", str(steps),
            "--agents-per-process", "10", "--tolerate-lost"]  # fmt: skip


def figures(result: dict) -> dict:
    steps = max(result["steps"], 1)
    cost = result.get("cost_ms_per_step", {})
    row = {
        "ok": result["ok"],
        "failure": result.get("failure"),
        "steps": result["steps"],
        "steps_per_second": result["steps_per_second"],
        "startup_s": result["startup_s"],
        "lost": len(result.get("lost_nodes", [])),
        "world_ms": cost.get("world"),
        "link_ms": cost.get("link"),
        "wait_ms": cost.get("wait"),
        "agents_cpu_ms": 1000 * result["cpu_s"]["agents"] / steps,
        "agent_cpu_ms_per_agent_step": 1000 * result["cpu_s"]["per_agent_node"] / steps,
        "xi": result["xi"],
        "theta": result["theta"],
    }
    if "p95_lateness_s" in result:
        row["p95_lateness_ms"] = 1000 * result["p95_lateness_s"]
    return row


def batch_equal(n: int, steps: int, result: dict) -> bool:
    overrides = {"agents": n, "fast": round(n * 15 / 50), "k": min(14, n - 1), "steps": steps}
    sim = BatchSimulation(load_scenario("evasive", overrides), replicas=1)
    sim.advance(steps)
    return result["xi"] == sim.xi_per_replica()[0] and result["theta"] == sim.theta_per_replica()[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200, help="steps of each new-transport run")
    parser.add_argument("--old-steps", type=int, default=60, help="steps of each old-transport run (0: none)")
    parser.add_argument("--sizes", default="50,100,200", help="lockstep fleet sizes")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for n in (int(s) for s in args.sizes.split(",")):
            for transport, steps in (("profile", args.steps), ("builtin-shm", args.old_steps)):
                if steps <= 0:
                    continue
                out = Path(scratch) / f"n{n}-{transport}"
                result = fleet(out, *size_args(n, steps), "--transport", transport)
                row = {"mode": "lockstep", "agents": n, "transport": transport, **figures(result)}
                if transport == "profile" and n == 200:
                    row["equals_batch"] = batch_equal(n, steps, result)
                rows.append(row)
        for transport, steps in (("profile", args.steps), ("builtin-shm", args.old_steps)):
            if steps <= 0:
                continue
            out = Path(scratch) / f"rt-{transport}"
            result = fleet(out, *size_args(100, steps), "--mode", "realtime", "--rate", "10", "--transport", transport)
            rows.append({"mode": "realtime 10 Hz", "agents": 100, "transport": transport, **figures(result)})
    if args.json:
        print(json.dumps({"load": load, "cpus": os.cpu_count(), "rows": rows}))
        return
    print(f"BoB fleet benchmark, evasive preset, k = 14, 10 agents per process; load: {load}")
    header = (
        "mode",
        "N",
        "transport",
        "steps/s",
        "lost",
        "world",
        "link",
        "wait",
        "agents CPU",
        "ms/agent-step",
        "p95 late",
    )
    widths = (14, 4, 11, 8, 5, 7, 7, 8, 10, 13, 9)
    print(" ".join(f"{h:>{w}}" for h, w in zip(header, widths, strict=True)) + "   (ms per step)")
    for r in rows:
        cells = [r["mode"], r["agents"], r["transport"], f"{r['steps_per_second']:.1f}", r["lost"],
                 *(f"{r[k]:.2f}" if r[k] is not None else "-" for k in ("world_ms", "link_ms", "wait_ms")),
                 f"{r['agents_cpu_ms']:.1f}", f"{r['agent_cpu_ms_per_agent_step']:.2f}",
                 f"{r['p95_lateness_ms']:.1f}" if "p95_lateness_ms" in r else "-"]  # fmt: skip
        line = " ".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True))
        failed = "" if r["ok"] else f"   FAILED: {r['failure']}"
        print(line + (f"   equals batch: {r['equals_batch']}" if "equals_batch" in r else "") + failed)
    for r in rows:
        if r["transport"] != "profile":
            continue
        old = next(
            (o for o in rows if o["transport"] != "profile" and o["mode"] == r["mode"] and o["agents"] == r["agents"]),
            None,
        )
        if old and old["steps_per_second"]:
            print(
                f"{r['mode']} N = {r['agents']}: {r['steps_per_second'] / old['steps_per_second']:.2f}x the old "
                "transport's steps/s"
            )


if __name__ == "__main__":
    main()
