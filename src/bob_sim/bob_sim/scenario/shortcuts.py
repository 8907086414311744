"""The command-line options that pick a scenario and override its parameters, shared by commands."""

import argparse

from bob_interfaces.validation import ParameterError, one_line
from bob_sim.scenario import Scenario, load_scenario
from bob_sim.scenario.loading import parse_value, resolve_key

# option dest -> the scenario key it sets
SHORTCUTS = {
    "agents": "fleet.agents",
    "fast": "fleet.fast",
    "targets": "targets.count",
    "k": "fleet.k",
    "k_fast": "fleet.k_fast",
    "memory": "agent.t_mem",
    "arena": "world.arena",
    "target_speed": "targets.speed",
    "steps": "run.steps",
    "seed": "run.seed",
    "replicas": "run.replicas",
    "radio_range": "radio.range",
    "radio_loss": "radio.loss",
    "radio_delay": "radio.delay",
}


def add_scenario_options(parser: argparse.ArgumentParser) -> None:
    """--scenario, the shortcut options, and --set key=value; the parser's usage errors become one line."""
    one_line_errors(parser)
    parser.add_argument("--scenario", default="evasive", help="preset name or YAML file (default: evasive)")
    parser.add_argument("--agents", type=int, metavar="N", help="number of buoys")
    parser.add_argument("--fast", type=int, metavar="F", help="how many of the N are fast (BoB-1)")
    parser.add_argument("--targets", type=int, metavar="J", help="number of targets")
    parser.add_argument("--k", type=int, metavar="K", help="topological neighbours of slow agents")
    parser.add_argument("--k-fast", type=int, metavar="K", help="topological neighbours of fast agents")
    parser.add_argument("--memory", type=int, metavar="T_MEM", help="memory length in steps")
    parser.add_argument("--arena", type=float, metavar="L", help="arena side length")
    parser.add_argument("--target-speed", type=float, metavar="V", help="target max speed v_o")
    parser.add_argument("--steps", type=int, metavar="T", help="steps per replica")
    parser.add_argument("--seed", type=int, metavar="S", help="run seed")
    parser.add_argument("--replicas", type=int, metavar="R", help="independent replicas")
    parser.add_argument("--radio-range", type=float, metavar="R", help="beacons are heard from at most this far")
    parser.add_argument(
        "--radio-loss", "--link-loss", dest="radio_loss", type=float, metavar="P", help="beacon loss probability"
    )
    parser.add_argument(
        "--radio-delay", "--link-delay", dest="radio_delay", type=int, metavar="D", help="beacon delay: up to D steps"
    )
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="any parameter, as section.name=value or an unambiguous name=value (repeatable)",
    )  # fmt: skip


def one_line_errors(parser: argparse.ArgumentParser) -> None:
    """Make `parser` report a usage error as one line `prog: error: ...` and exit 2 (no usage block)."""

    def error(message: str) -> None:
        parser.exit(2, f"{parser.prog}: error: {one_line(message)}\n")

    parser.error = error


def overrides_from(args: argparse.Namespace) -> dict[str, object]:
    """The overrides that the options ask for, as `section.name` keys, --set last."""
    overrides: dict[str, object] = {
        key: getattr(args, dest) for dest, key in SHORTCUTS.items() if getattr(args, dest) is not None
    }
    for item in args.set:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError("--set", item, "KEY=VALUE, e.g. --set agent.t_mem=10")
        value = parse_value(text.strip())
        section, name = resolve_key(key, value)
        overrides[f"{section}.{name}"] = value
    return overrides


def scenario_from(args: argparse.Namespace) -> Scenario:
    """The validated scenario the options describe."""
    return load_scenario(args.scenario, overrides_from(args))
