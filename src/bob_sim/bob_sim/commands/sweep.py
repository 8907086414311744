"""`bob-sim sweep`: a grid over any parameters, replicas per point, run through Dask."""

import argparse
import sys
from pathlib import Path

from bob_interfaces.validation import ParameterError, check_int
from bob_sim.experiments.grid import parse_axis, points
from bob_sim.experiments.sweep import run_sweep
from bob_sim.scenario.shortcuts import add_scenario_options, overrides_from


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("sweep", help="run a parameter grid through Dask, streaming rows to disk")
    add_scenario_options(parser)
    parser.add_argument(
        "--grid", action="append", default=[], metavar="KEY=VALUES", required=True,
        help="an axis: k=1:49 (inclusive range, optional :step) or fast=0,15,30,45 (repeatable)",
    )  # fmt: skip
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="results.csv / results.jsonl here")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler")
    parser.add_argument("--workers", type=int, metavar="W", help="LocalCluster worker processes (default: cores)")
    parser.add_argument("--resume", action="store_true", help="complete the sweep already in --out")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    overrides = overrides_from(args)
    replicas = check_int("run.replicas", overrides.pop("run.replicas", 1), 1)
    if args.workers is not None and args.workers < 1:
        raise ParameterError("--workers", args.workers, "an integer >= 1")
    grid = points([parse_axis(spec) for spec in args.grid])
    from tqdm import tqdm

    with tqdm(unit="run", file=sys.stderr, dynamic_ncols=True, desc="sweep") as bar:

        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.n = done
            bar.refresh()

        rows = run_sweep(
            args.scenario, overrides, grid, replicas, args.out, args.scheduler, args.workers, args.resume, progress
        )
    print(f"{len(rows)} rows ({len(grid)} points x {replicas} replicas) in {args.out / 'results.csv'}")
    return 0
