"""`bob-sim snapshot` and `bob-sim animate`: draw replica 0 of a scenario as a PNG, GIF or MP4."""

import argparse
import math
from pathlib import Path

from bob_interfaces.validation import ParameterError
from bob_sim.scenario.shortcuts import add_scenario_options, scenario_from

SNAPSHOT_STEPS = 2000  # default --steps of snapshot (the scenarios' run.steps is far too long to draw)
ANIMATE_STEPS = 1000  # default --steps of animate


def add_parser(commands: argparse._SubParsersAction) -> None:
    snapshot = commands.add_parser(
        "snapshot", help="draw the state after --steps steps as a PNG",
        description="Simulate replica 0 of a scenario and draw its final state "
        f"(--steps defaults to {SNAPSHOT_STEPS}).",
    )  # fmt: skip
    add_scenario_options(snapshot)
    _add_drawing_options(snapshot, "FILE.png")
    snapshot.set_defaults(handler=handle_snapshot)

    animate = commands.add_parser(
        "animate", help="draw a run as an animated GIF (or MP4 with ffmpeg)",
        description="Simulate replica 0 of a scenario and draw a frame every --every steps "
        f"(--steps defaults to {ANIMATE_STEPS}).",
    )  # fmt: skip
    add_scenario_options(animate)
    animate.add_argument("--every", type=int, default=10, metavar="N", help="one frame every N steps (default: 10)")
    animate.add_argument("--fps", type=float, default=10.0, help="frames per second (default: 10)")
    _add_drawing_options(animate, "FILE.gif|FILE.mp4")
    animate.set_defaults(handler=handle_animate)


def _add_drawing_options(parser: argparse.ArgumentParser, out: str) -> None:
    parser.add_argument(
        "--attraction-lines", action="store_true", help="draw a thin line from each agent to its attraction point"
    )
    parser.add_argument("--out", type=Path, required=True, metavar=out, help="the file to write")


def _scenario(args: argparse.Namespace, default_steps: int):
    if args.steps is None:
        args.steps = default_steps
    return scenario_from(args)


def handle_snapshot(args: argparse.Namespace) -> int:
    from bob_sim.experiments import drawing  # matplotlib only when drawing

    path = drawing.check_snapshot_path(args.out)
    scenario = _scenario(args, SNAPSHOT_STEPS)
    recording = drawing.record(scenario, scenario.run.steps, every=scenario.run.steps)
    path.parent.mkdir(parents=True, exist_ok=True)
    drawing.save_snapshot(recording, path, attraction_lines=args.attraction_lines)
    print(path)
    return 0


def handle_animate(args: argparse.Namespace) -> int:
    if args.every < 1:
        raise ParameterError("--every", args.every, "an integer >= 1")
    if not (math.isfinite(args.fps) and args.fps > 0):
        raise ParameterError("--fps", args.fps, "a finite number > 0")
    from bob_sim.experiments import drawing  # matplotlib only when drawing

    path = drawing.check_animation_path(args.out)
    scenario = _scenario(args, ANIMATE_STEPS)
    recording = drawing.record(scenario, scenario.run.steps, every=args.every)
    path.parent.mkdir(parents=True, exist_ok=True)
    drawing.save_animation(recording, path, fps=args.fps, attraction_lines=args.attraction_lines)
    print(path)
    return 0
