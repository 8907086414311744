"""Lost runs replayed: each run again from its sweep's manifest (the same configuration, seed and replica key,
so the same run), and what happened in it (docs/LOST-RUNS.md).

A replay finds the run's longest stretch in which no target was covered (in windows of `run.window` steps), runs
it once more to the middle of that stretch and measures, over `window` steps there, the share of buoys held in
place (each buoy's positions spread less than 2 v_max), the target's heading and the spread of its path across its
direction, and its least distance to any buoy.
"""

import json
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.experiments.campaign import FRESH, MORE, stored_rows
from bob_sim.experiments.figure import Figure
from bob_sim.experiments.lost import lost_runs
from bob_sim.experiments.sweep import MANIFEST, RowStore
from bob_sim.scenario import load_scenario
from bob_sim.version import code_version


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
    windows = -(-steps // whole.window)
    start, length = longest_unseen(whole.win_covered[0, :windows] == 0)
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
        "seen_at_the_end": bool(whole.win_covered[0, windows - 1]),
        "held_share": float((spread < 2 * sim.agent_vmax).mean()),
        "target_heading": float(sim.targets[0]["heading"][0]),
        "target_path_spread_across": across,
        "least_distance": gap,
        "seed": scenario.run.seed,
        "replica": row["replica"],
        "config": overrides,
        "version": code_version(),
    }


def sweep_parts(figure_runs: Path) -> list[str]:
    """A figure's sweep directories under its rows: the grid (''), its extra replicas (more/R) and its fresh ones."""
    extra = sorted(str(p.relative_to(figure_runs)) for p in (figure_runs / MORE).glob("*") if p.is_dir())
    return ["", *extra, FRESH]


def replay_figure(runs: Path, name: str, window: int) -> Iterator[dict]:
    """A record per lost run of the figure `name` in `runs` (the reproduce --out directory), each checked to be the
    same run as its row (the same Xi)."""
    for part in sweep_parts(runs / name):
        where = runs / name / part
        rows = RowStore(where, None).load()
        if not rows:
            continue
        manifest = json.loads((where / MANIFEST).read_text())
        keys = list(manifest["grid"][0])
        for lost in lost_runs(rows, keys):
            row = lost.row
            record = {"figure": name, "part": part or "grid", "point": {k: row[k] for k in keys},
                      "median_xi": lost.median, **replay(manifest, row, window)}  # fmt: skip
            if not math.isclose(record["xi"], row["xi"], rel_tol=1e-9):
                raise RuntimeError(f"the replay of {name} {record['point']} replica {row['replica']} gave Xi "
                                   f"{record['xi']}, its row {row['xi']}: not the same run")  # fmt: skip
            yield record


def changed_verdicts(runs: Path, figure: Figure) -> list[str]:
    """The claims of the figure whose verdict changes when its lost runs are left out."""
    grid, fresh = map(figure.distinct_runs, stored_rows(runs / figure.name))

    def kept(rows: list[dict]) -> list[dict]:
        lost = {id(run.row) for run in lost_runs(rows, figure.keys)}
        return [r for r in rows if id(r) not in lost]

    with_lost = figure.check(figure.data(grid, fresh))
    try:
        without = figure.check(figure.data(kept(grid), kept(fresh)))
    except (ValueError, KeyError) as error:  # an optimum moved to a cell with no fresh replicas to value it on
        return [f"{figure.name}: cannot be judged without the lost runs: an optimum moves to a cell with no fresh "
                f"replicas ({error})"]  # fmt: skip
    return [
        f"{figure.name}: {a.text} {a.verdict} -> {b.verdict} without the lost runs ({b.numbers})"
        for a, b in zip(with_lost.claims, without.claims, strict=True)
        if a.verdict != b.verdict
    ]
