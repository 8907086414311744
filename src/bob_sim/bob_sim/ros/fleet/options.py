"""Options of `bob-fleet` for watching and recording, and the spawn of the viewer nodes they ask for.

The orchestrator adds them to its parser (`add_options`), checks them (`check_options`), passes
`recorder_parameters` to the recorder's parameters, and starts `spawn_viewers` with the other nodes:

    --view [PORT]       serve the live browser view on http://127.0.0.1:PORT/ (no PORT: a free one)
    --markers           publish /swarm/markers for RViz (bob_bringup's rviz/fleet.rviz shows them)
    --markers-repulsion the markers with each buoy's repulsion radius as a ring (implies --markers)
    --storage sqlite3|mcap   the bag storage of --record (default sqlite3)
"""

import argparse
import queue
import socket
import sys
from collections.abc import Callable
from pathlib import Path

from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet.processes import Child, spawn

STORAGES = ("sqlite3", "mcap")  # the bag storages of --record (bob_sim.ros.recorder.bag maps them to rosbags' plugins)


def add_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--view", nargs="?", type=int, const=0, default=None, metavar="PORT",
        help="serve the live browser view on http://127.0.0.1:PORT/ (without PORT: a free port)",
    )  # fmt: skip
    parser.add_argument("--markers", action="store_true", help="publish /swarm/markers (RViz) from a markers node")
    parser.add_argument(
        "--markers-repulsion", action="store_true",
        help="the markers also draw each buoy's repulsion radius, as its agent reports it on /diagnostics "
        "(implies --markers)",
    )  # fmt: skip
    parser.add_argument(
        "--storage", choices=tuple(STORAGES), default="sqlite3", help="the storage of --record's bag (default: sqlite3)"
    )


def check_options(args: argparse.Namespace) -> None:
    """Raise ParameterError for a port out of range or in use (so the run never starts without its view)."""
    if args.view is None:
        return
    if not 0 <= args.view <= 65535:
        raise ParameterError("--view", args.view, "a TCP port in [0, 65535] (0 or none: a free one)")
    if args.view:
        with socket.socket() as probe:
            try:
                probe.bind(("127.0.0.1", args.view))
            except OSError as error:
                raise ParameterError("--view", args.view, f"a free TCP port on 127.0.0.1 ({error.strerror})") from None


def wants_markers(args: argparse.Namespace) -> bool:
    """Whether the run has a markers node (`--markers`, or `--markers-repulsion` alone)."""
    return args.markers or args.markers_repulsion


def recorder_parameters(args: argparse.Namespace) -> dict[str, object]:
    """What the recorder's parameters (params.yaml, /recorder) take from these options."""
    return {"storage": args.storage}


def spawn_viewers(
    args: argparse.Namespace,
    scenario_file: Path,
    env_for: Callable[[str], dict[str, str]],
    logs: Path,
    events: queue.Queue,
    on_host: Callable[[str, list[str]], list[str]] = lambda _name, command: command,
    ros_args: list[str] | None = None,
) -> list[Child]:
    """Start the view node (`--view`; it reports `{"event": "view", "url": ...}` on `events`) and the
    markers node (`--markers`, `--markers-repulsion`), each in its own process group, as `spawn` does for every node;
    `env_for(name)` is a process's environment, `on_host(name, command)` the command run on its host,
    `ros_args` more `--ros-args` arguments of both (the fleet namespace's: `__ns` and remaps)."""
    python, scenario = sys.executable, ["-p", f"scenario_file:={scenario_file}", *(ros_args or [])]
    children = []
    if args.view is not None:
        command = [python, "-m", "bob_sim.ros.viewers.view", "--ros-args", *scenario, "-p", f"port:={args.view}"]
        children.append(spawn("view", on_host("view", command), env_for("view"), logs, events))
    if wants_markers(args):
        repulsion = ["-p", f"repulsion:={int(args.markers_repulsion)}"]
        command = [python, "-m", "bob_sim.ros.viewers.markers", "--ros-args", *scenario, *repulsion]
        children.append(spawn("markers", on_host("markers", command), env_for("markers"), logs, None))
    return children
