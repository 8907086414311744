"""`bob-sim lost-runs`: replay the lost runs of `bob-sim reproduce` figures, or say which verdicts they change."""

import argparse
import json
from pathlib import Path

from bob_interfaces.validation import check_int
from bob_sim.experiments import figures as registry
from bob_sim.experiments.lost_replay import changed_verdicts, replay_figure


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "lost-runs",
        help="replay the lost runs of reproduce figures (docs/LOST-RUNS.md)",
        description="A lost run is a replica whose Xi is below 3/4 of the median of its point. `replay` runs each "
        "again and writes one JSON row per lost run; `verdicts` prints each claim whose verdict changes without them.",
    )
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    for name, text in (("replay", "run each lost run again and measure it"),
                       ("verdicts", "the verdicts that change without the lost runs (runs nothing)")):  # fmt: skip
        action = actions.add_parser(name, help=text)
        action.add_argument("figures", nargs="+", metavar="FIGURE", help=", ".join(registry.names()))
        action.add_argument("--runs", type=Path, required=True, metavar="DIR", help="the reproduce --out directory")
        if name == "replay":
            action.add_argument("--out", type=Path, required=True, metavar="FILE", help="JSON lines, one per lost run")
            action.add_argument("--window", type=int, default=1000, metavar="STEPS", help="steps measured mid-stretch")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    figures = [registry.select(name)[0] for name in args.figures]
    if args.action == "verdicts":
        for figure in figures:
            print("\n".join(changed_verdicts(args.runs, figure)) or f"{figure.name}: no verdict changes")
        return 0
    check_int("--window", args.window, 1)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w") as out:
        for figure in figures:
            for record in replay_figure(args.runs, figure.name, args.window):
                out.write(json.dumps(record) + "\n")
                out.flush()
                print(f"{figure.name} {record['point']} replica {record['replica']}: Xi {record['xi']:.3f} "
                      f"(median {record['median_xi']:.3f}), unseen {record['unseen_steps']:,} steps from "
                      f"{record['unseen_from_step']:,}, held {record['held_share']:.2f}, heading "
                      f"{record['target_heading']:.4f}, least distance {record['least_distance']:.2f}")  # fmt: skip
    return 0
