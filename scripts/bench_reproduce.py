"""What the full-fidelity `bob-sim reproduce --figure all` costs on this machine.

Times a sample of full-fidelity points (400,000 steps each, one numba thread, as a Dask task runs
them; CPU time, which other load does not inflate), extrapolates every figure's full runs (grid and
fresh) from the measured cost per step (the sample of the nearest fleet size, scaled by N^2), and
times the same small sweep through the Dask LocalCluster with 1 and with 2 workers, alternately,
twice each (the ratio is the scaling, measured in this run). With `--old REV`, each sample point is
timed with that git revision's batch kernels as well, in the same command, and the totals are given at
both costs. Writes the figures as JSON for REPORT.md's "Full-fidelity cost" section.

    .venv/bin/python scripts/bench_reproduce.py [--steps 400000] [--scaling-steps 100000] [--old REV]
        [--out docs/full-cost.json]
"""

import argparse
import json
import os
import tempfile
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

from old_engine import old_engine  # scripts/old_engine.py: sys.path[0] is scripts/ when a script runs

from bob_sim.experiments.figures import FIGURES
from bob_sim.experiments.sweep import Task, plan, run_sweep, run_task
from bob_sim.scenario.model import scenario_from_dict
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


Costs = dict[int, float]  # CPU seconds per step, by fleet size


def sample_costs(steps: int, old: Callable | None, rev: str | None) -> tuple[list[str], Costs, Costs]:
    """Time every sample point (and with `old`, revision `rev`'s kernels too): the table's lines and the
    CPU seconds per step by fleet size, today's and the old engine's."""
    head = "| sample point (full fidelity) | N | steps | CPU seconds | µs per step |"
    lines = [head + (f" {rev}: µs per step | speed-up |" if old else ""), "|---|---|---|---|---|"]
    lines[-1] += "---|---|" if old else ""
    per_step: dict[int, list[float]] = {}
    old_per_step: dict[int, list[float]] = {}
    for name, point in SAMPLE:
        task = sample_task(name, point, steps)
        cpu = run_task(task)["cpu_s"]
        per_step.setdefault(agents_of(task), []).append(cpu / steps)
        line = f"| {name} {point} | {agents_of(task)} | {steps:,} | {cpu:.1f} | {1e6 * cpu / steps:.1f} |"
        if old:
            old_cpu = old(scenario_from_dict(task.config), steps)[0]
            old_per_step.setdefault(agents_of(task), []).append(old_cpu / steps)
            line += f" {1e6 * old_cpu / steps:.1f} | {old_cpu / cpu:.2f} |"
        lines.append(line)
        print(line, flush=True)
    return lines, mean_by_size(per_step), mean_by_size(old_per_step)


def mean_by_size(samples: dict[int, list[float]]) -> Costs:
    """The mean of each fleet size's samples."""
    return {n: sum(v) / len(v) for n, v in samples.items()}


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
    parser.add_argument("--old", metavar="REV", help="also time the sample points with this revision's kernels")
    parser.add_argument("--out", type=Path, default=Path("docs/full-cost.json"), help="JSON for REPORT.md")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = old_engine(args.old, Path(tmp)) if args.old else None
        run_task(sample_task(*SAMPLE[0], 100))  # load the compiled kernels outside the timings
        if old:
            old(scenario_from_dict(sample_task(*SAMPLE[0], 100).config), 100)
        lines, cost, old_cost = sample_costs(args.steps, old, args.old)
    total, old_total = 0.0, 0.0
    header = "| figure | full runs (grid + fresh, at most) | core-hours at the sampled cost |"
    lines += ["", header + (f" at {args.old}'s cost |" if old else ""), "|---|---|---|" + ("---|" if old else "")]
    for figure in FIGURES:
        full = figure.full
        grid = [figure.overrides(p) for p in full.grid]
        tasks = plan(figure.scenario, {**figure.fixed, "run.steps": full.steps}, grid, 1)
        runs = sum(figure.runs(False))  # fresh runs valued at the grid's mean cost per run
        sizes = [agents_of(t) for t in tasks]
        core_s = sum(step_cost(cost, n) * full.steps for n in sizes) * runs / len(tasks)
        old_s = sum(step_cost(old_cost, n) * full.steps for n in sizes) * runs / len(tasks) if old else 0.0
        total, old_total = total + core_s, old_total + old_s
        lines.append(f"| {figure.name} | {runs:,} | {core_s / 3600:.1f} |" + (f" {old_s / 3600:.1f} |" if old else ""))
    lines.append(f"| **all** | | **{total / 3600:.1f}** (wall: {total / 7200:.1f} h on 2 workers) |"
                 + (f" {old_total / 3600:.1f} |" if old else ""))  # fmt: skip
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
        "command": f"python scripts/bench_reproduce.py --steps {args.steps} --scaling-steps {args.scaling_steps}"
        + (f" --old {args.old}" if args.old else ""),
        "version": code_version(),
        "when": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC") + f", {os.cpu_count()} cores",
        "lines": lines,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
