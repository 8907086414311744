"""`bob-sim factorial`: the paper-vs-reference modelling choices crossed at the cells of the disagreements."""

import argparse
import sys
from pathlib import Path

from bob_interfaces.validation import check_int
from bob_sim.experiments import factorial
from bob_sim.experiments.confirmatory import run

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
    found = factorial.effects(run.stored_rows(args.rows / SHORT), run.stored_rows(args.rows / LONG))
    print("\n".join(factorial.table(found)))
    print()
    print("\n".join(factorial.main_effects(found)))
    return 0


def _progress(done: int, total: int) -> None:
    print(f"\rfactorial: {done:,} of {total:,} runs", end="", file=sys.stderr, flush=True)
