"""Replay the lost runs of `bob-sim reproduce` figures and say how each was lost (docs/LOST-RUNS.md).

    .venv/bin/python scripts/lost_runs.py --runs docs/runs-full --out results/lost-runs.jsonl k-sweep theta-xi

A lost run is a replica whose Xi is below 3/4 of the median of its point (`bob_sim.experiments.lost`). Each is
run again from its sweep's manifest (same configuration, seed and replica key, so the same run), and measured:
the longest stretch in which no target was covered (in windows of `run.window` steps), and over `--window`
steps in the middle of that stretch the share of buoys held in place (each buoy's positions spread less than
2 v_max), the target's heading and the spread of its path across its direction, and its least distance to
any buoy.
One row per lost run, with its seed, full configuration and the code version.

    .venv/bin/python scripts/lost_runs.py --runs docs/runs-full --verdicts k-sweep theta-xi

prints instead each claim whose verdict changes when the lost runs are left out (nothing is run).
"""

import argparse
import json
import math
from pathlib import Path

import numpy as np

from bob_sim.commands.reproduce import MORE, stored_rows
from bob_sim.engine.batch import BatchSimulation
from bob_sim.experiments.figures import select
from bob_sim.experiments.lost import lost_runs
from bob_sim.scenario import load_scenario
from bob_sim.version import code_version


def sweep_of(directory: Path) -> tuple[list[dict], dict]:
    """The rows and the manifest of one sweep directory (a figure's grid or its fresh cells); no rows if it
    holds none."""
    rows_path = directory / "results.jsonl"
    if not rows_path.exists():
        return [], {}
    rows = [json.loads(line) for line in rows_path.read_text().splitlines() if line.strip()]
    return rows, json.loads((directory / "sweep.json").read_text())


def extra_parts(figure_runs: Path) -> list[str]:
    """The sub-directories of a figure's rows holding extra replicas of chosen grid points (`--at`): more/R."""
    return sorted(str(path.relative_to(figure_runs)) for path in (figure_runs / MORE).glob("*") if path.is_dir())


def longest_unseen(unseen: np.ndarray) -> tuple[int, int]:
    """(first window, length) of the longest stretch of windows in which no target was covered."""
    best, run = (0, 0), 0
    for index, empty in enumerate(unseen):
        run = run + 1 if empty else 0
        if run > best[1]:
            best = (index - run + 1, run)
    return best


def replay(manifest: dict, row: dict, window: int) -> dict:
    """Run one row's run again to find its longest unseen stretch, then once more to the middle of that stretch,
    and measure the buoys and the target over `window` steps there."""
    overrides = {**manifest["overrides"], **manifest["grid"][row["point"]]}
    scenario = load_scenario(manifest["scenario"], overrides)
    whole = BatchSimulation(scenario, replicas=1, first_replica=row["replica"])
    steps = scenario.run.steps
    whole.advance(steps)
    start, length = longest_unseen(whole.win_covered[0, : -(-steps // whole.window)] == 0)
    start, length = start * whole.window, length * whole.window
    sim = BatchSimulation(scenario, replicas=1, first_replica=row["replica"])
    sim.advance(max(start + length // 2 - window // 2, 0))
    xs, ys, tx, ty, gap = [], [], [], [], math.inf
    for _ in range(window):
        sim.advance(1)
        a, t = sim.agents[0], sim.targets[0]
        xs.append(a["x"].copy())
        ys.append(a["y"].copy())
        tx.append(t["x"].copy())
        ty.append(t["y"].copy())
        for m in range(len(t)):
            gap = min(gap, float(np.hypot(a["x"] - t["x"][m], a["y"] - t["y"][m]).min()))
    xs, ys, tx, ty = map(np.array, (xs, ys, tx, ty))
    spread = np.maximum(xs.max(0) - xs.min(0), ys.max(0) - ys.min(0))
    across = min(float(np.ptp(tx[:, 0])), float(np.ptp(ty[:, 0])))  # a straight axis-aligned path: about 0
    return {
        "xi": whole.xi_per_replica()[0],
        "unseen_from_step": start,
        "unseen_steps": length,
        "measured_at_step": sim.t - window,
        "seen_at_the_end": bool(whole.win_covered[0, -(-steps // whole.window) - 1]),
        "held_share": float((spread < 2 * sim.agent_vmax).mean()),
        "target_heading": float(sim.targets[0]["heading"][0]),
        "target_path_spread_across": across,
        "least_distance": gap,
        "seed": scenario.run.seed,
        "replica": row["replica"],
        "config": overrides,
        "version": code_version(),
    }


def verdicts(runs: Path, figure_name: str) -> list[str]:
    """The claims of one figure whose verdict changes when its lost runs are left out."""
    figure = select(figure_name)[0]
    grid, fresh = map(figure.distinct_runs, stored_rows(runs / figure_name))

    def found(grid_rows: list[dict], fresh_rows: list[dict]):
        return figure.check(figure.data(grid_rows, fresh_rows))

    def kept(rows: list[dict]) -> list[dict]:
        lost = {id(run.row) for run in lost_runs(rows, figure.keys)}
        return [r for r in rows if id(r) not in lost]

    with_lost = found(grid, fresh)
    try:
        without = found(kept(grid), kept(fresh))
    except (ValueError, KeyError) as error:  # an optimum moved to a cell with no fresh replicas to value it on
        return [
            f"{figure_name}: cannot be judged without the lost runs: an optimum moves to a cell with no fresh "
            f"replicas ({error})"
        ]
    return [
        f"{figure_name}: {a.text} {a.verdict} -> {b.verdict} without the lost runs ({b.numbers})"
        for a, b in zip(with_lost.claims, without.claims, strict=True)
        if a.verdict != b.verdict
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("figures", nargs="+", help="figure names (directories under --runs)")
    parser.add_argument("--runs", type=Path, default=Path("docs/runs-full"), help="the reproduce --out directory")
    parser.add_argument("--out", type=Path, help="JSONL file to write, one row per lost run")
    parser.add_argument("--verdicts", action="store_true", help="print the verdicts that change without the lost runs")
    parser.add_argument("--window", type=int, default=1000, help="the steps measured mid-stretch (default 1000)")
    args = parser.parse_args()
    if args.verdicts:
        for figure in args.figures:
            print("\n".join(verdicts(args.runs, figure)) or f"{figure}: no verdict changes")
        return
    if args.out is None:
        parser.error("--out FILE is needed to replay the lost runs (or --verdicts)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w") as out:
        for figure in args.figures:
            for part in ("", *extra_parts(args.runs / figure), "fresh"):
                rows, manifest = sweep_of(args.runs / figure / part)
                if not rows:
                    continue
                keys = list(manifest["grid"][0])
                for lost in lost_runs(rows, keys):
                    row = lost.row
                    record = {"figure": figure, "part": part or "grid", "point": {k: row[k] for k in keys},
                              "median_xi": lost.median, **replay(manifest, row, args.window)}  # fmt: skip
                    if not math.isclose(record["xi"], row["xi"], rel_tol=1e-9):
                        raise SystemExit(f"replay of {figure} {record['point']} replica {row['replica']} gave Xi "
                                         f"{record['xi']}, the row has {row['xi']}: not the same run")  # fmt: skip
                    out.write(json.dumps(record) + "\n")
                    out.flush()
                    print(f"{figure} {record['point']} replica {row['replica']}: Xi {record['xi']:.3f} "
                          f"(median {lost.median:.3f}), unseen {record['unseen_steps']:,} steps "
                          f"from {record['unseen_from_step']:,} (seen at the end: {record['seen_at_the_end']}), "
                          f"held {record['held_share']:.2f}, heading {record['target_heading']:.4f}, "
                          f"path spread across {record['target_path_spread_across']:.2g}, "
                          f"least distance {record['least_distance']:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
