"""Does undamped search motion keep a memoryless swarm moving? (docs/SPLIT-K.md, issue 11)

    .venv/bin/python scripts/search_motion.py --out results/search-motion/rows.jsonl
    .venv/bin/python scripts/search_motion.py --summarise results/search-motion/rows.jsonl

A searching agent without an attraction point moves by v_att = omega * v_i plus repulsion (docs/model.md C.3):
at omega = 1 its last velocity carries on undamped; at omega < 1 it decays, and repulsion alone moves it.
For each omega, replicas of 50 BoB-0 with t_mem = 0 (no memory) run `--steps` steps; over the last `--window`
steps, every step, the rows record: the mean speed over agents (the distance actually moved, as a share of
v_max; and the commanded speed, which a wall does not change), the share of agents nearly still (moved less
than 1% of v_max), the share held at a wall (at the clamp bound), and the share of the
arena's unit cells visited by any agent in the window; with Xi and Theta over the run and over the window.
Each row carries the seed, replica, full configuration and code version.
"""

import argparse
import json
from pathlib import Path

import numba
import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.experiments.statistics import estimate
from bob_sim.scenario import load_scenario
from bob_sim.version import code_version

STILL = 0.01  # a speed below this share of v_max counts as still


def window_measures(sim: BatchSimulation, window: int, v_max: float, bound: float, arena: float) -> list[dict]:
    """Step `window` more steps, recording per replica the motion measures over them."""
    r, n = sim.agents.shape
    speed = np.zeros(r)
    commanded = np.zeros(r)
    still = np.zeros(r)
    walled = np.zeros(r)
    cells = int(np.ceil(arena))
    visited = np.zeros((r, cells, cells), bool)
    covered0, tracked0 = sim.win_covered.sum(axis=1), sim.win_tracking.sum(axis=1)
    for _ in range(window):
        before = sim.agents[["x", "y"]].copy()
        sim.advance(1)
        a = sim.agents
        s = np.hypot(a["x"] - before["x"], a["y"] - before["y"]) / v_max  # moved, not commanded (walls clamp)
        speed += s.mean(axis=1)
        commanded += (np.hypot(a["vx"], a["vy"]) / v_max).mean(axis=1)
        still += (s < STILL).mean(axis=1)
        walled += ((np.abs(a["x"]) >= bound) | (np.abs(a["y"]) >= bound)).mean(axis=1)
        ix = np.clip(((a["x"] + arena / 2) // 1).astype(int), 0, cells - 1)
        iy = np.clip(((a["y"] + arena / 2) // 1).astype(int), 0, cells - 1)
        for q in range(r):
            visited[q, ix[q], iy[q]] = True
    covered = sim.win_covered.sum(axis=1) - covered0
    tracked = sim.win_tracking.sum(axis=1) - tracked0
    j = sim.scenario.target_count
    return [
        {
            "mean_speed_share": speed[q] / window,
            "commanded_speed_share": commanded[q] / window,
            "still_share": still[q] / window,
            "wall_share": walled[q] / window,
            "cells_visited_share": float(visited[q].mean()),
            "xi_window": covered[q] / (window * j),
            "theta_window": tracked[q] / (window * n),
        }
        for q in range(r)
    ]


MEASURES = ("mean_speed_share", "commanded_speed_share", "still_share", "wall_share", "cells_visited_share",
            "xi_window", "xi")  # fmt: skip


def summarise(path: Path) -> None:
    """Each condition's measures: mean [95% Student-t interval] over its replicas, as a Markdown table."""
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    conditions: dict[tuple[float, int], list[dict]] = {}
    for row in rows:
        conditions.setdefault((row["omega"], row["t_mem"]), []).append(row)
    print("| omega | t_mem | n | " + " | ".join(MEASURES) + " |")
    print("|---" * (3 + len(MEASURES)) + "|")
    for (omega, t_mem), group in sorted(conditions.items()):
        cells = []
        for name in MEASURES:
            e = estimate([r[name] for r in group])
            low, high = e.interval()
            cells.append(f"{e.value:.3f} [{low:.3f}, {high:.3f}]")
        print(f"| {omega} | {t_mem} | {len(group)} | " + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="JSON lines, one per (omega, replica), appended")
    parser.add_argument("--summarise", type=Path, metavar="ROWS", help="print the table of a rows file and stop")
    parser.add_argument("--omega", type=float, action="append", help="repeatable (default: 1, 0.9, 0.5)")
    parser.add_argument("--memory", type=int, default=0, help="t_mem (default 0: memoryless)")
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--window", type=int, default=1000)
    parser.add_argument("--replicas", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    if args.summarise:
        summarise(args.summarise)
        return
    if args.out is None:
        parser.error("--out is required (or --summarise ROWS)")
    numba.set_num_threads(args.threads)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    version = code_version()
    for omega in args.omega or [1.0, 0.9, 0.5]:
        overrides = {"fleet.agents": 50, "fleet.fast": 0, "agent.t_mem": args.memory, "agent.omega": omega,
                     "run.steps": args.steps, "run.seed": args.seed}  # fmt: skip
        scenario = load_scenario("evasive", overrides)
        sim = BatchSimulation(scenario, replicas=args.replicas)
        sim.advance(args.steps - args.window)
        world = scenario.world
        bound = world.arena / 2 - world.wall_margin
        measures = window_measures(sim, args.window, scenario.fleet.v_slow, bound, world.arena)
        with args.out.open("a") as handle:
            for replica, (m, xi, theta) in enumerate(
                zip(measures, sim.xi_per_replica(), sim.theta_per_replica(), strict=True)
            ):
                row = {"omega": omega, "t_mem": args.memory, "replica": replica, "seed": args.seed,
                       "steps": args.steps, "window": args.window, "xi": xi, "theta": theta, **m,
                       "version": version, "config": scenario.to_dict()}  # fmt: skip
                handle.write(json.dumps(row) + "\n")
        print(f"omega={omega}: " + ", ".join(f"{k}={np.mean([m[k] for m in measures]):.3f}" for k in measures[0]))


if __name__ == "__main__":
    main()
