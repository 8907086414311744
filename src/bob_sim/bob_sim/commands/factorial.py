"""`bob-sim factorial`: the paper-vs-reference modelling choices crossed at the cells of the disagreements."""

import argparse
import sys
from pathlib import Path

from bob_interfaces.validation import check_int
from bob_sim.experiments import factorial
from bob_sim.experiments import figures as registry
from bob_sim.experiments.confirmatory import run
from bob_sim.experiments.report import figures_name, report_order, write_report

SHORT, LONG = "short", "lost"  # the sub-directories of the 100,000-step runs and of the lost-run cell's


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("factorial", help="the modelling choices crossed at the disagreements' cells",
                                 description=factorial.__doc__.split("\n\n")[0])  # fmt: skip
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    running = actions.add_parser("run", help="run (or complete) the factorial")
    running.add_argument("--out", type=Path, required=True, metavar="DIR")
    running.add_argument("--workers", type=int, default=2, metavar="W")
    running.add_argument("--part", choices=(SHORT, LONG, "all"), default="all",
                         help=f"the {factorial.STEPS:,}-step cells, the lost-run cell, or both (default)")  # fmt: skip
    analysing = actions.add_parser("analyse", help="the effects at every combination, and each choice's main effect")
    analysing.add_argument("--rows", type=Path, required=True, metavar="DIR")
    analysing.add_argument("--report", type=Path, metavar="DIR", help="write the section and figure into DIR's report")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    if args.action == "run":
        check_int("--workers", args.workers, 1)
        parts = [(SHORT, True, factorial.STEPS), (LONG, False, factorial.LOST_STEPS)]
        for name, short, steps in parts:
            if args.part in (name, "all"):
                made = run.run(args.out / name, args.workers, _progress, factorial.families(short), steps,
                               factorial.SEED, factorial.run_measured)  # fmt: skip
                print(f"\nfactorial: {made} {name} runs made; rows in {args.out / name}")
        return 0
    short, long = run.stored_rows(args.rows / SHORT), run.stored_rows(args.rows / LONG)
    found = factorial.effects(short, long)
    print("\n".join(factorial.decisions(found)))
    print("\n".join(factorial.table(found)))
    print()
    print("\n".join(factorial.main_effects(found)))
    if args.report:
        rows = short + long
        about = {
            "runs": len(rows),
            "cpu_s": sum(r["cpu_s"] for r in rows),
            "versions": sorted({r["version"] for r in rows}),
        }
        factorial.plot(found, args.report / figures_name("full") / "factorial.png")
        text = factorial.section(found, about, figures_name("full"))
        path = write_report(args.report, None, report_order(registry.names()), {"factorial": text})
        print(f"factorial: section in {path}")
    return 0


def _progress(done: int, total: int) -> None:
    print(f"\rfactorial: {done:,} of {total:,} runs", end="", file=sys.stderr, flush=True)
