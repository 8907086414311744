"""`bob-sim`: the batch simulator's command line."""

import argparse
import sys
from collections.abc import Sequence

from bob_interfaces.validation import ParameterError
from bob_sim.commands import adaptive, composition, confirm, draw, export, factorial, lost_runs, reproduce, view
from bob_sim.commands import run as run_command
from bob_sim.commands import sweep as sweep_command
from bob_sim.scenario.shortcuts import one_line_errors


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bob-sim", description="The BoB batch simulator.")
    one_line_errors(parser)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run_command.add_parser(commands)
    draw.add_parser(commands)
    sweep_command.add_parser(commands)
    reproduce.add_parser(commands)
    confirm.add_parser(commands)
    lost_runs.add_parser(commands)
    adaptive.add_parser(commands)
    factorial.add_parser(commands)
    composition.add_parser(commands)
    view.add_parser(commands)
    export.add_parser(commands)
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except ParameterError as error:
        print(f"bob-sim: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bob-sim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
