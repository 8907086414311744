"""`bob-sim confirm`: the pre-registered confirmatory run of the paper's claims (docs/PREREGISTRATION.md)."""

import argparse
import sys
from pathlib import Path

from bob_interfaces.validation import check_int
from bob_sim.experiments import figures as registry
from bob_sim.experiments.confirmatory import analysis, design, run, summary
from bob_sim.experiments.report import CONFIRMATORY, CONFIRMATORY_EXPLORATORY, figures_name, report_order, write_report


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "confirm",
        help="the pre-registered confirmatory run of the paper's claims",
        description="Plan, run and analyse the confirmatory test of the paper's claims fixed in "
        "bob_sim.experiments.confirmatory.design (docs/PREREGISTRATION.md).",
    )
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    planned = actions.add_parser("plan", help="the runs and their estimated cost, from exploratory rows")
    planned.add_argument("--exploratory", type=Path, action="append", default=[], metavar="DIR",
                         help="exploratory rows whose CPU times price the plan (repeatable)")  # fmt: skip
    running = actions.add_parser("run", help="run (or complete) the confirmatory plan")
    running.add_argument("--out", type=Path, required=True, metavar="DIR", help="the rows go here")
    running.add_argument("--workers", type=int, default=2, metavar="W", help="local worker processes (default 2)")
    analysing = actions.add_parser("analyse", help="decide the paper's claims on rows")
    analysing.add_argument("--rows", type=Path, metavar="DIR", help="confirmatory rows (a `run --out` directory)")
    analysing.add_argument("--exploratory", type=Path, action="append", default=[], metavar="DIR",
                           help="or exploratory rows (seed 0; repeatable): the same estimands on them")  # fmt: skip
    analysing.add_argument("--with-lost", action="store_true", help="keep the lost runs (the secondary estimand)")
    analysing.add_argument("--json", type=Path, metavar="FILE", help="also write the verdicts as JSON here")
    analysing.add_argument(
        "--report", type=Path, metavar="DIR",
        help="write the verdicts into DIR's REPORT.md: with --rows its confirmatory section and figures/"
        f"{CONFIRMATORY}, with --exploratory figures/{CONFIRMATORY_EXPLORATORY} (the summary's side by side)",
    )  # fmt: skip
    covering = actions.add_parser("coverage", help="the coverage of the optimum estimator, simulated")
    covering.add_argument("--exploratory", type=Path, action="append", required=True, metavar="DIR")
    covering.add_argument("--datasets", type=int, default=1000, metavar="D", help="simulated datasets per window")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    if args.action == "plan":
        planned = run.plan()
        families = dict.fromkeys(p.family for p in planned)
        print(f"seed {design.SEED}, {design.STEPS:,} steps per run, {len(planned):,} runs")
        rows = run.exploratory_rows(args.exploratory) if args.exploratory else []
        for name in families:
            mine = [p for p in planned if p.family == name]
            priced = f", about {run.cost(mine, rows)[0] / 3600:.2f} core-hours" if rows else ""
            print(f"  {name:<16} {len(mine):>5,} runs{priced}")
        if rows:
            total, missing = run.cost(planned, rows)
            print(f"  all: about {total / 3600:.2f} core-hours ({missing} configurations priced by the median)")
        return 0
    if args.action == "run":
        check_int("--workers", args.workers, 1)
        made = run.run(args.out, args.workers, _progress)
        print(f"\nconfirm: {made} runs made; rows in {args.out}")
        return 0
    if args.action == "coverage":
        check_int("--datasets", args.datasets, 10)
        print("\n".join(analysis.coverage_table(run.exploratory_rows(args.exploratory), args.datasets)))
        return 0
    rows = run.stored_rows(args.rows) if args.rows else run.exploratory_rows(args.exploratory)
    results = analysis.verdicts(rows, lost=args.with_lost)
    lost, runs = analysis.lost_count(rows)
    print("\n".join(summary.table(results)))
    print(f"\n{summary.tallies(results)}; {lost} lost runs of {runs} ({'kept' if args.with_lost else 'left out'})")
    about = {"rows": str(args.rows or [str(p) for p in args.exploratory]), "seeds": sorted({r["seed"] for r in rows}),
             "versions": sorted({r["version"] for r in rows}), "lost": lost, "runs": runs,
             "cpu_s": sum(r.get("cpu_s", 0.0) for r in rows), "with_lost": args.with_lost}  # fmt: skip
    if args.json:
        summary.write(args.json, results, about)
    if args.report:
        name = CONFIRMATORY if args.rows else CONFIRMATORY_EXPLORATORY
        summary.write(args.report / figures_name("full") / name, results, about)
        sections = (
            {"confirmatory": summary.section(results, analysis.verdicts(rows, lost=True), about)} if args.rows else {}
        )
        path = write_report(args.report, None, report_order(registry.names()), sections)
        print(f"confirm: verdicts in {path}")
    return 0


def _progress(done: int, total: int) -> None:
    print(f"\rconfirm: {done:,} of {total:,} runs", end="", file=sys.stderr, flush=True)
