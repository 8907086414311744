"""`bob-sim composition`: k* and Theta* over the swarm's composition (the paper's open question)."""

import argparse
import sys
from pathlib import Path

from bob_interfaces.validation import check_int
from bob_sim.experiments import composition
from bob_sim.experiments import figures as registry
from bob_sim.experiments.confirmatory import run
from bob_sim.experiments.confirmatory.measures import Pool
from bob_sim.experiments.figure import PAPER_STEPS
from bob_sim.experiments.report import figures_name, report_order, write_report


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("composition", help="k* and Theta* against the number of fast agents",
                                 description=composition.__doc__.split("\n\n")[0])  # fmt: skip
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    for name, text in (("run", "run the window points no stored row has"), ("analyse", "the table and figure")):
        action = actions.add_parser(name, help=text)
        action.add_argument("--exploratory", type=Path, required=True, metavar="DIR", help="the rows there are")
        action.add_argument("--out", type=Path, required=True, metavar="DIR", help="the new rows (not under DIR)")
        if name == "run":
            action.add_argument("--workers", type=int, default=2, metavar="W")
        else:
            action.add_argument(
                "--report", type=Path, metavar="DIR", help="write the section and figure into DIR's report"
            )
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    stored = run.exploratory_rows([args.exploratory])
    if args.action == "run":
        check_int("--workers", args.workers, 1)
        needed = composition.families(Pool.of(stored))
        made = run.run(args.out, args.workers, _progress, needed, PAPER_STEPS, composition.SEED)
        print(f"\ncomposition: {made} runs made; rows in {args.out}")
        return 0
    new = run.stored_rows(args.out)
    found = composition.curves(Pool.of(stored + new))
    print("\n".join(composition.table(found)))
    for targets, (slope, intercept) in composition.fits(found).items():
        print(f"J = {targets}: log k* = {intercept:.3f} {slope:+.3f} x (share of fast agents)")
    if args.report:
        composition.plot(found, args.report / figures_name("full") / "composition.png")
        text = composition.section(found, {"new": len(new)}, figures_name("full"))
        path = write_report(args.report, None, report_order(registry.names()), {"composition": text})
        print(f"composition: section in {path}")
    return 0


def _progress(done: int, total: int) -> None:
    print(f"\rcomposition: {done:,} of {total:,} runs", end="", file=sys.stderr, flush=True)
