"""Fresh full-fidelity replicas of the split-k cells, with or without a model option (docs/SPLIT-K.md).

    .venv/bin/python scripts/split_k_runs.py run --out results/split-k/base --workers 2
    .venv/bin/python scripts/split_k_runs.py run --set agent.network=symmetric --out results/split-k/symmetric
    .venv/bin/python scripts/split_k_runs.py summarise results/split-k/base results/split-k/symmetric

`run` runs the cells (k_s, k_f) of the paper's split-k scenario (bob_sim.experiments.figures.split_k: 30 BoB-0
+ 10 BoB-1, J = 1, t_mem = 20) on replicas numbered from 2000, apart from the grid's and the figure's fresh
ones, through the project's sweep (rows carry seed, steps, code version; sweep.json the full configuration).
`summarise` pools the directories by option setting and prints each cell's Xi and Theta, the differences of every
cell to (10, 10) (Welch-t and replica-bootstrap 95% intervals) and how often each cell is best when the replicas
are resampled; a cell that an option leaves unchanged (k_repulsion = k_s = k_f) is taken from the default rows.
"""

import argparse
import json
from pathlib import Path

import numpy as np

from bob_sim.experiments.figures.split_k import FIGURE, NAMED
from bob_sim.experiments.statistics import BOOTSTRAP_SEED, DRAWS, Estimate, estimate
from bob_sim.experiments.sweep import ROWS_JSONL, run_sweep
from bob_sim.scenario.shortcuts import SHORTCUTS, overrides_from

FIRST_REPLICA = 2000  # the grid uses 0.., the figure's fresh replicas 1000..: these keys are new
PAPER = (10, 10)


def run(args: argparse.Namespace) -> None:
    overrides = {**FIGURE.fixed, "run.steps": args.steps, "run.seed": args.seed, **options(args.set)}
    cells = [tuple(c) for c in args.cell] if args.cell else NAMED
    grid = [{"fleet.k": k_s, "fleet.k_fast": k_f} for k_s, k_f in cells]
    rows = run_sweep(FIGURE.scenario, overrides, grid, args.replicas, args.out, workers=args.workers,
                     resume=args.resume, first_replica=args.first_replica, compact=True)  # fmt: skip
    print(f"{len(rows)} rows in {args.out / ROWS_JSONL}")


def options(items: list[str]) -> dict[str, object]:
    """`--set KEY=VALUE` items as scenario keys, as bob-sim parses them."""
    return overrides_from(argparse.Namespace(set=items, **dict.fromkeys(SHORTCUTS)))


def replica_values(directories: list[Path]) -> dict[str, dict[tuple[int, int], dict[str, np.ndarray]]]:
    """Per option setting (the sweep's overrides beyond the figure's), each cell's per-replica Xi and Theta,
    pooled over the sweep directories with that setting."""
    cells: dict[str, dict[tuple[int, int], list[dict]]] = {}
    for directory in directories:
        options = json.loads((directory / "sweep.json").read_text())["overrides"]
        extra = {k: v for k, v in options.items() if k not in FIGURE.fixed and not k.startswith("run.")}
        rows = [json.loads(line) for line in (directory / ROWS_JSONL).read_text().splitlines() if line.strip()]
        group = cells.setdefault(json.dumps(extra, sort_keys=True), {})
        for row in rows:
            group.setdefault((row["fleet.k"], row["fleet.k_fast"]), []).append(row)
    return {
        name: {c: {m: np.array([r[m] for r in rs]) for m in ("xi", "theta")} for c, rs in sorted(group.items())}
        for name, group in cells.items()
    }


def borrowed(setting: str, cell: tuple[int, int]) -> bool:
    """Whether `cell` under this option setting is the default model (k_repulsion = k_s = k_f)."""
    extra = json.loads(setting)
    return list(extra) == ["agent.k_repulsion"] and cell == (extra["agent.k_repulsion"],) * 2


def bootstrap_best(values: dict[tuple[int, int], np.ndarray]) -> dict[tuple[int, int], float]:
    """How often each cell has the highest mean when every cell's replicas are resampled with replacement."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    cells = list(values)
    means = np.stack([rng.choice(values[c], (DRAWS, values[c].size)).mean(axis=1) for c in cells])
    wins = np.bincount(means.argmax(axis=0), minlength=len(cells))
    return {c: wins[q] / DRAWS for q, c in enumerate(cells)}


def bootstrap_interval(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """A 95% percentile interval of mean(a) - mean(b), resampling the replicas of each."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    diff = rng.choice(a, (DRAWS, a.size)).mean(axis=1) - rng.choice(b, (DRAWS, b.size)).mean(axis=1)
    low, high = np.quantile(diff, [0.025, 0.975])
    return float(low), float(high)


def interval(e: Estimate) -> str:
    low, high = e.interval()
    return f"{e.value:.4f} [{low:.4f}, {high:.4f}]"


def summarise(args: argparse.Namespace) -> None:
    settings = replica_values(args.directories)
    defaults = settings.get("{}", {})
    for setting, values in settings.items():
        for cell in NAMED:
            if cell not in values and cell in defaults and borrowed(setting, cell):
                values[cell] = defaults[cell]  # the same runs: this option leaves the cell unchanged
        values = dict(sorted(values.items()))
        best = bootstrap_best({c: v["xi"] for c, v in values.items()})
        print(f"## {setting if setting != '{}' else 'defaults'}")
        print("| (k_s, k_f) | n | Xi [95% t-CI] | Theta [95% t-CI] | Xi - Xi(10,10) [95% t-CI] "
              "| same, [95% bootstrap] | P(best), bootstrap |")  # fmt: skip
        print("|---|---|---|---|---|---|---|")
        for cell, v in values.items():
            xi = estimate(v["xi"])
            diff = boot = "-"
            if PAPER in values and cell != PAPER:
                diff = interval(xi - estimate(values[PAPER]["xi"]))
                boot = "[{:.4f}, {:.4f}]".format(*bootstrap_interval(v["xi"], values[PAPER]["xi"]))
            print(f"| {cell} | {v['xi'].size} | {interval(xi)} | {interval(estimate(v['theta']))} | {diff} | {boot} "
                  f"| {best[cell]:.3f} |")  # fmt: skip
        print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(required=True)
    runner = commands.add_parser("run", help="run the cells on fresh replicas")
    runner.add_argument("--out", type=Path, required=True)
    runner.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a model option")
    runner.add_argument("--cell", action="append", nargs=2, type=int, metavar=("K_S", "K_F"),
                        help="a cell (repeatable; default: (6,14) (10,14) (10,10) (14,14))")  # fmt: skip
    runner.add_argument("--replicas", type=int, default=10)
    runner.add_argument("--first-replica", type=int, default=FIRST_REPLICA)
    runner.add_argument("--steps", type=int, default=FIGURE.full.steps)
    runner.add_argument("--seed", type=int, default=0)
    runner.add_argument("--workers", type=int, default=2)
    runner.add_argument("--resume", action="store_true")
    runner.set_defaults(handler=run)
    summary = commands.add_parser("summarise", help="print the cells' estimates")
    summary.add_argument("directories", type=Path, nargs="+")
    summary.set_defaults(handler=summarise)
    args = parser.parse_args()
    args.handler(args)


if __name__ == "__main__":
    main()
