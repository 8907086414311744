"""`bob-sim reproduce`: run the paper's experiments through the Dask sweep, plot them and write the report."""

import argparse
import os
import shlex
from datetime import UTC, datetime
from pathlib import Path

from bob_interfaces.validation import ParameterError, check_int
from bob_sim.experiments import figures as registry
from bob_sim.experiments.campaign import More, chosen_points, cluster, plan_table, reproduce, what_more_decides
from bob_sim.experiments.figure import REPLICAS, Figure
from bob_sim.experiments.report import RunInfo, figures_name, report_order, write_report
from bob_sim.scenario.model import MAX_SEED
from bob_sim.version import code_version


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "reproduce",
        help="regenerate the paper's figures and the reproduction report",
        description="Run the seed paper's experiments through Dask and write a PNG, the CSV of its points and a "
        "report section per figure (REPORT.md in full mode, REPORT-quick.md with --quick).",
    )
    parser.add_argument(
        "--figure", required=True, metavar="NAME", help="one of " + ", ".join(registry.names()) + ", or all"
    )
    parser.add_argument("--quick", action="store_true", help="25,000 steps per run and coarser grids")
    parser.add_argument("--out", type=Path, metavar="DIR", help="sweep rows here (default: results/reproduce-MODE)")
    parser.add_argument("--report", type=Path, metavar="DIR", help="the report and its figures here (default: --out)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="run seed (default: 0)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler")
    parser.add_argument("--workers", type=int, metavar="W", help="LocalCluster worker processes (default: cores)")
    parser.add_argument(
        "--replicas", type=int, metavar="R",
        help=f"replicas of every grid point (default {REPLICAS}); with --resume, more than before adds replicas",
    )  # fmt: skip
    parser.add_argument(
        "--at", action="append", default=[], metavar="KEY=VALUES",
        help="with --at-replicas, for one figure: the grid points whose KEY is among VALUES (repeatable, all must "
        "match), e.g. --at fast=8,10 --at k=12",
    )  # fmt: skip
    parser.add_argument(
        "--at-replicas", type=int, metavar="R", help="replicas in all of the points --at chooses (more than the grid's)"
    )
    parser.add_argument(
        "--at-fresh", action="store_true",
        help="with --at: choose among the held-out cells of the rows in --out and give them R fresh replicas in all "
        "(more than the figure's fresh ones), on which they are valued",
    )  # fmt: skip
    parser.add_argument("--resume", action="store_true", help="complete the sweeps already in --out")
    parser.add_argument(
        "--plan", action="store_true",
        help="print the runs each figure needs (with --at: what they would decide, from the rows in --out), run none",
    )  # fmt: skip
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    chosen = registry.select(args.figure)
    check_int("--seed", args.seed, 0, MAX_SEED)
    if args.workers is not None:
        check_int("--workers", args.workers, 1)
    if args.replicas is not None:
        check_int("--replicas", args.replicas, 2)
        chosen = [figure.with_replicas(args.replicas) for figure in chosen]
    mode = "quick" if args.quick else "full"
    out = args.out or Path("results") / f"reproduce-{mode}"
    more = _more(args, chosen, out)
    if args.plan:
        print(plan_table(chosen, args.quick, more, out))
        if more:
            print(what_more_decides(chosen[0], out / chosen[0].name, more))
        return 0
    report_dir = args.report or out
    load, cores = os.getloadavg()[0], os.cpu_count() or 1
    with cluster(args.scheduler, args.workers) as (address, workers):
        started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        info = RunInfo(mode, args.seed, code_version(), command(args, out, report_dir), started,
                       f"{workers} Dask workers", load, cores)  # fmt: skip
        for figure in chosen:
            text = reproduce(figure, mode, args.seed, out, report_dir, address, workers, args.resume, more)
            path = write_report(report_dir, info, report_order(registry.names()), {figure.name: text})
            print(f"{figure.name}: {report_dir / figures_name(mode) / figure.name}.png, section in {path}", flush=True)
    return 0


def _more(args: argparse.Namespace, chosen: list[Figure], out: Path) -> More | None:
    """The points --at chooses for one figure, with the replicas --at-replicas gives them (None without --at)."""
    if not args.at and args.at_replicas is None and not args.at_fresh:
        return None
    if not args.at or args.at_replicas is None:
        allowed = "--at KEY=VALUES together with --at-replicas R (and --at-fresh for fresh replicas)"
        raise ParameterError("--at", " ".join(args.at) or "none", allowed)
    if len(chosen) != 1:
        raise ParameterError("--figure", args.figure, f"one figure with --at: {', '.join(registry.names())}")
    return chosen_points(chosen[0], args.at, args.at_replicas, args.at_fresh, args.quick, out)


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
