"""`bob-sim reproduce`: run the paper's experiments through the Dask sweep, plot them and write REPORT.md."""

import argparse
import contextlib
import csv
import json
import os
import shlex
import sys
import time
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path

from bob_interfaces.validation import ParameterError, check_int
from bob_sim.experiments.analysis import aggregate
from bob_sim.experiments.claims import CHECKS
from bob_sim.experiments.figures import NAMES, Experiment, experiments
from bob_sim.experiments.plots import PLOTS
from bob_sim.experiments.report import RunInfo, Timing, section, write_report
from bob_sim.experiments.sweep import run_sweep
from bob_sim.scenario.model import MAX_SEED
from bob_sim.version import code_version

WALL = "wall.json"  # the sweep's wall seconds so far, summed over resumed invocations


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "reproduce",
        help="regenerate the paper's figures and REPORT.md",
        description="Run the seed paper's experiments (MODEL.md section 8) through Dask and write a PNG, the CSV "
        "of its points and a REPORT.md section per figure.",
    )
    parser.add_argument("--figure", required=True, metavar="NAME", help="one of " + ", ".join(NAMES) + ", or all")
    parser.add_argument("--quick", action="store_true", help="fewer steps, coarser grids, fewer replicas")
    parser.add_argument("--out", type=Path, metavar="DIR", help="sweep rows here (default: results/reproduce-MODE)")
    parser.add_argument("--report", type=Path, metavar="DIR", help="REPORT.md and figures/ here (default: --out)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="run seed (default: 0)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler")
    parser.add_argument("--workers", type=int, metavar="W", help="LocalCluster worker processes (default: cores)")
    parser.add_argument("--resume", action="store_true", help="complete the sweeps already in --out")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    chosen = experiments(args.figure)
    check_int("--seed", args.seed, 0, MAX_SEED)
    if args.workers is not None:
        check_int("--workers", args.workers, 1)
    mode = "quick" if args.quick else "full"
    out = args.out or Path("results") / f"reproduce-{mode}"
    report_dir = args.report or out
    load, cores = os.getloadavg()[0], os.cpu_count() or 1
    with cluster(args.scheduler, args.workers) as (address, workers):
        started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        info = RunInfo(mode, args.seed, code_version(), command(args, out, report_dir), started,
                       f"{workers} Dask workers", load, cores)  # fmt: skip
        for experiment in chosen:
            text = reproduce(experiment, mode, args.seed, out, report_dir, address, workers, args.resume)
            path = write_report(report_dir, info, {experiment.name: text})
            print(f"{experiment.name}: {report_dir / 'figures' / experiment.name}.png, section in {path}", flush=True)
    return 0


def command(args: argparse.Namespace, out: Path, report_dir: Path) -> str:
    """The command line that regenerates this report (cluster options left out: they change no result)."""
    words = [
        "bob-sim",
        "reproduce",
        "--figure",
        args.figure,
        *(["--quick"] if args.quick else []),
        "--out",
        str(out),
        *(["--report", str(report_dir)] if report_dir != out else []),
        *(["--seed", str(args.seed)] if args.seed else []),
    ]
    return shlex.join(words)


@contextlib.contextmanager
def cluster(scheduler: str | None, workers: int | None) -> Iterator[tuple[str, int]]:
    """(scheduler address, worker count): the given scheduler, or one LocalCluster for every figure."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler, timeout=30) as client:
            yield scheduler, len(client.scheduler_info()["workers"])
        return
    count = workers or os.cpu_count() or 1
    with LocalCluster(
        n_workers=count, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0"
    ) as local:
        yield local.scheduler_address, count


def reproduce(
    experiment: Experiment, mode: str, seed: int, out: Path, report_dir: Path, address: str, workers: int, resume: bool
) -> str:
    """Run one experiment's sweep, write its CSV and PNG; its REPORT.md section."""
    from tqdm import tqdm

    settings = experiment.settings(mode == "quick")
    overrides = {**experiment.overrides, "run.steps": settings.steps, "run.seed": seed}
    record = out / experiment.name / WALL
    before = json.loads(record.read_text())["wall_s"] if resume and record.exists() else 0.0
    started = time.perf_counter()
    with tqdm(unit="run", file=sys.stderr, dynamic_ncols=True, desc=experiment.name) as bar:

        def progress(done: int, total: int) -> None:
            bar.total, bar.n = total, done
            bar.refresh()

        rows = run_sweep(
            experiment.scenario,
            overrides,
            list(settings.points),
            settings.replicas,
            out / experiment.name,
            address,
            None,
            resume,
            progress,
        )
    wall = before + time.perf_counter() - started
    record.write_text(json.dumps({"wall_s": wall}) + "\n")
    points = aggregate(rows, experiment.keys)
    figures = report_dir / "figures"
    write_points(figures / f"{experiment.name}.csv", points, settings.steps, seed)
    found = CHECKS[experiment.name](points)
    title = f"{experiment.title} ({mode}: {settings.steps:,} steps, {settings.replicas} replicas, mean ± SE)"
    PLOTS[experiment.name](points, found, title, figures / f"{experiment.name}.png")
    timing = Timing(wall, sum(r["elapsed_s"] for r in rows), len(rows), settings.steps, workers)
    return section(experiment, mode, found, timing, seed)


def write_points(path: Path, points: list[dict], steps: int, seed: int) -> None:
    """The aggregated points as CSV, each row with steps, seed and code version."""
    if not points:
        raise ParameterError("points", 0, "at least one aggregated point")
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [{**p, "steps": steps, "seed": seed, "version": code_version()} for p in points]
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
