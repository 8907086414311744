"""What the full-fidelity `bob-sim reproduce --figure all` costs on this machine.

Times a sample of full-fidelity points (400,000 steps each, one numba thread, as a Dask task runs
them; CPU time, which other load does not inflate), extrapolates every figure's full runs (grid and
fresh) from the measured cost per step (the sample of the nearest fleet size, scaled by N^2), and
times the same small sweep through the Dask LocalCluster with 1 and with 2 workers, alternately,
twice each (the ratio is the scaling, measured in this run).
Writes the figures as JSON for REPORT.md's "Full-fidelity cost" section.

    .venv/bin/python scripts/bench_reproduce.py [--steps 400000] [--scaling-steps 100000] [--out docs/full-cost.json]
"""

import argparse
import json
import os
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

from bob_sim.experiments.figures import FIGURES
from bob_sim.experiments.sweep import Task, plan, run_sweep, run_task
from bob_sim.version import code_version

SAMPLE = [  # (experiment, one of its full-grid points)
    ("k-sweep", {"fleet.fast": 0, "targets.count": 1, "fleet.k": 14}),
    ("k-sweep", {"fleet.fast": 45, "targets.count": 3, "fleet.k": 40}),
    ("density", {"fleet.agents": 30, "fleet.fast": 10, "world.arena": 445.0}),
    ("split-k", {"fleet.k": 10, "fleet.k_fast": 24}),
]


def sample_task(name: str, point: dict, steps: int) -> Task:
    figure = next(f for f in FIGURES if f.name == name)
    return plan(figure.scenario, {**figure.fixed, "run.steps": steps}, [point], 1)[0]


def agents_of(task: Task) -> int:
    return task.config["fleet"]["agents"]


def step_cost(cost: dict[int, float], agents: int) -> float:
    """Seconds per step at N = `agents`: the sample of the nearest N, scaled by (N / N_sample)^2."""
    nearest = min(cost, key=lambda n: abs(n - agents))
    return cost[nearest] * (agents / nearest) ** 2


def scaling(workers: int, tasks: int, steps: int) -> float:
    """Wall seconds of a sweep of `tasks` independent runs through a LocalCluster of `workers`."""
    grid = [{"fleet.k": 4 + i} for i in range(tasks)]
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        run_sweep("evasive", {"run.steps": steps}, grid, 1, Path(out), workers=workers)
        return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400_000, help="steps per sample point (default: 400,000)")
    parser.add_argument("--scaling-steps", type=int, default=100_000, help="steps per run of the scaling sweep")
    parser.add_argument("--out", type=Path, default=Path("docs/full-cost.json"), help="JSON for REPORT.md")
    args = parser.parse_args()
    run_task(sample_task(*SAMPLE[0], 100))  # load the compiled kernels outside the timings
    lines = ["| sample point (full fidelity) | N | steps | CPU seconds | µs per step |", "|---|---|---|---|---|"]
    per_step: dict[int, list[float]] = {}
    for name, point in SAMPLE:
        task = sample_task(name, point, args.steps)
        row = run_task(task)
        per_step.setdefault(agents_of(task), []).append(row["cpu_s"] / args.steps)
        lines.append(f"| {name} {point} | {agents_of(task)} | {args.steps:,} | {row['cpu_s']:.1f} | "
                     f"{1e6 * row['cpu_s'] / args.steps:.1f} |")  # fmt: skip
        print(lines[-1], flush=True)
    cost = {n: sum(v) / len(v) for n, v in per_step.items()}
    total = 0.0
    lines += ["", "| figure | full runs (grid + fresh, at most) | core-hours at the sampled cost |", "|---|---|---|"]
    for figure in FIGURES:
        full = figure.full
        grid = [figure.overrides(p) for p in full.grid]
        tasks = plan(figure.scenario, {**figure.fixed, "run.steps": full.steps}, grid, 1)
        runs = sum(figure.runs(False))  # fresh runs valued at the grid's mean cost per run
        core_s = sum(step_cost(cost, agents_of(t)) * full.steps for t in tasks) * runs / len(tasks)
        total += core_s
        lines.append(f"| {figure.name} | {runs:,} | {core_s / 3600:.1f} |")
    lines.append(f"| **all** | | **{total / 3600:.1f}** (wall: {total / 7200:.1f} h on 2 workers) |")
    tasks, steps = 8, args.scaling_steps
    heading = f"Dask scaling: the same sweep of {tasks} independent {steps:,}-step runs, cluster start-up included"
    lines += ["", heading + ", measured alternately:", "", "| workers | wall s |", "|---|---|"]  # fmt: skip
    walls: dict[int, list[float]] = {1: [], 2: []}
    for workers in (1, 2, 1, 2):
        walls[workers].append(scaling(workers, tasks, steps))
        lines.append(f"| {workers} | {walls[workers][-1]:.1f} |")
        print(lines[-1], flush=True)
    speedup = min(walls[1]) / min(walls[2])
    lines += ["", f"Speed-up of 2 workers over 1 (best of each): {speedup:.2f}"]
    print(lines[-1])
    record = {
        "command": f"python scripts/bench_reproduce.py --steps {args.steps} --scaling-steps {args.scaling_steps}",
        "version": code_version(),
        "when": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC") + f", {os.cpu_count()} cores",
        "lines": lines,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
