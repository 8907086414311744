"""Benchmark of the ROS 2 fleet: lockstep steps/s for N = 10, 25, 50 (J = 1), one agent process per
buoy and agents grouped per process, CPU per agent node, and realtime mode at 10 Hz for N = 50.

    .venv/bin/python scripts/bench_fleet.py [--steps 300] [--json]

Each configuration is one `bob-fleet --json` run of the evasive preset (15 fast of 50, the same
share of fewer buoys); CPU figures include each process's start-up.
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def fleet(out: Path, *args: str) -> dict:
    command = [sys.executable, "-m", "bob_sim.ros.orchestrator", *args, "--out", str(out), "--json"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    if done.returncode != 0:
        raise SystemExit(f"bob-fleet {' '.join(args)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for n in (10, 25, 50):
            for per in (1, 10):
                fast = str(round(n * 15 / 50))
                result = fleet(
                    Path(scratch) / f"n{n}p{per}", "--agents", str(n), "--fast", fast, "--k", str(min(14, n - 1)),
                    "--steps", str(args.steps), "--agents-per-process", str(per),
                )  # fmt: skip
                row = {"mode": "lockstep", "agents": n, "agents_per_process": per}
                rows.append({**row, **_figures(result, args.steps)})
        result = fleet(
            Path(scratch) / "rt", "--fast", "15", "--steps", str(args.steps), "--mode", "realtime", "--rate", "10",
            "--agents-per-process", "10",
        )  # fmt: skip
        rows.append({"mode": "realtime 10 Hz", "agents": 50, "agents_per_process": 10, **_figures(result, args.steps)})
    if args.json:
        print(json.dumps(rows))
        return
    print(f"BoB fleet benchmark, evasive preset, {args.steps} steps per run")
    header = ("mode", "N", "per proc", "steps/s", "startup s", "CPU ms/step/agent", "world ms/step")
    widths = (15, 4, 8, 8, 9, 18, 13)
    print(" ".join(f"{h:>{w}}" for h, w in zip(header, widths, strict=True)))
    for r in rows:
        print(f"{r['mode']:>15} {r['agents']:>4} {r['agents_per_process']:>8} {r['steps_per_second']:>8.1f} "
              f"{r['startup_s']:>9.1f} {r['agent_cpu_ms_per_step']:>18.2f} {r['world_cpu_ms_per_step']:>13.2f}"
              + (f"   max lateness {r['max_lateness_s'] * 1000:.1f} ms" if "max_lateness_s" in r else ""))  # fmt: skip


def _figures(result: dict, steps: int) -> dict:
    cpu = result["cpu_s"]
    figures = {
        "steps_per_second": result["steps_per_second"],
        "startup_s": result["startup_s"],
        "agent_cpu_ms_per_step": 1000 * cpu["per_agent_node"] / steps,
        "world_cpu_ms_per_step": 1000 * cpu["world"] / steps,
        "xi": result["xi"],
    }
    if "max_lateness_s" in result:
        figures["max_lateness_s"] = result["max_lateness_s"]
    return figures


if __name__ == "__main__":
    main()
