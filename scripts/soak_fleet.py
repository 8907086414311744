"""Soak test of fleet start-up: many consecutive short fleets (N = 10 to 20, 1, 5 or 10 agents per
process, seeds varied); how many had a node that never became ready (deaf: the start-up round trip
failed), a node lost while alive, or a process that died.

    .venv/bin/python scripts/soak_fleet.py [--starts 100] [--steps 20] [--spawn-gap S] [--json]

Each start is one `bob-fleet --json --tolerate-lost` run (so a lost node is counted, not fatal), with a
start-up timeout of --startup-timeout seconds. The machine's load (`uptime`) is printed with the counts.
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

PER_PROCESS = (1, 5, 10)


def start(out: Path, n: int, per: int, seed: int, args: argparse.Namespace) -> dict:
    command = [
        sys.executable, "-m", "bob_sim.ros.fleet.cli", "--agents", str(n), "--k", "4", "--arena", "12",
        "--steps", str(args.steps), "--seed", str(seed), "--agents-per-process", str(per), "--tolerate-lost",
        "--startup-timeout", str(args.startup_timeout), "--out", str(out), "--json",
    ]  # fmt: skip
    if args.spawn_gap is not None:
        command += ["--spawn-gap", str(args.spawn_gap)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    lines = done.stdout.strip().splitlines()
    result = json.loads(lines[-1]) if lines else {"ok": False, "failure": done.stderr[-500:], "dead_nodes": []}
    return {
        "agents": n,
        "agents_per_process": per,
        "status": done.returncode,
        "deaf": "not ready in time" in (result.get("failure") or ""),
        "lost": len(result.get("lost_nodes", [])),
        "exited": sum(d.get("cause") == "exited" for d in result.get("dead_nodes", [])),
        "startup_s": result.get("startup_s"),
        "failure": result.get("failure"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--starts", type=int, default=100)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--spawn-gap", type=float, help="seconds between spawns (default: bob-fleet's)")
    parser.add_argument("--startup-timeout", type=float, default=60.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    runs = []
    with tempfile.TemporaryDirectory() as scratch:
        for i in range(args.starts):
            n, per = 10 + i % 11, PER_PROCESS[i % len(PER_PROCESS)]
            runs.append(start(Path(scratch) / f"s{i}", n, per, i, args))
            if not args.json:
                r = runs[-1]
                print(f"start {i + 1}: N = {n}, {per} per process: startup {r['startup_s'] or 0:.1f} s, "
                      f"deaf {r['deaf']}, lost {r['lost']}, exited {r['exited']}", file=sys.stderr)  # fmt: skip
    summary = {
        "load": load,
        "spawn_gap_s": args.spawn_gap,
        "starts": len(runs),
        "with_deaf_node": sum(r["deaf"] for r in runs),
        "with_lost_node": sum(r["lost"] > 0 for r in runs),
        "with_dead_process": sum(r["exited"] > 0 for r in runs),
        "failed": sum(r["status"] != 0 for r in runs),
        "mean_startup_s": sum(r["startup_s"] or 0 for r in runs) / max(len(runs), 1),
    }
    if args.json:
        print(json.dumps({**summary, "runs": runs}))
        return
    gap = "bob-fleet's default" if args.spawn_gap is None else f"{args.spawn_gap} s"
    print(f"BoB fleet soak, spawn gap {gap}; load: {load}")
    print(f"  {summary['starts']} start-ups: {summary['with_deaf_node']} with a deaf node, {summary['with_lost_node']} "
          f"with a lost node, {summary['with_dead_process']} with a dead process, {summary['failed']} failed; "
          f"mean start-up {summary['mean_startup_s']:.1f} s")  # fmt: skip


if __name__ == "__main__":
    main()
