"""bob-fleet's own options, declared once: each is a Param (bob_interfaces.params) with its command-line form.

The parser (`add_arguments`), the checks (`FleetOptions`, `check_environment`) and the launch file's
arguments (`launch_argv`) derive from this table; the options the world node shares (mode, rate, timeout,
...) take their Param from WorldSettings. The scenario's options (--scenario, --agents, --set, ...) are
bob_sim.scenario.shortcuts'.
"""

import argparse
import dataclasses
import socket
from dataclasses import dataclass
from pathlib import Path

from bob_interfaces import topics
from bob_interfaces.params import Param, check_fields, params_of
from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet import netns
from bob_sim.ros.fleet.processes import SPAWN_GAP_S, default_spawn_gap
from bob_sim.ros.world_node.settings import WorldSettings

DEFAULT_STEPS = 2000  # a fleet run's steps unless --steps (or the scenario file's run.steps via --set) says
TRANSPORTS = ("profile", "builtin-shm")
HOSTS = ("single", "netns")
DRIVERS = ("none", "sim")
STORAGES = ("sqlite3", "mcap")  # the bag storages of --record (bob_sim.ros.recorder.bag maps them to rosbags' plugins)
WORLD = params_of(WorldSettings)
SHARED = ("mode", "rate", "timeout", "startup_timeout", "record_trajectory")  # the options that are world settings


def option(default: object, description: str, metavar: str | None = None, const: object = None, **facts: object):
    """A FleetOptions field: its Param, and its command-line form (`metavar`; `const`: the value of the
    option given without one)."""
    return shared(Param(default, description, **facts), metavar, const)


def shared(spec: Param, metavar: str | None = None, const: object = None):
    """A FleetOptions field whose Param another owner declares (the world node's settings)."""
    return dataclasses.field(default=spec.default, metadata={"param": spec, "metavar": metavar, "const": const})


@dataclass(frozen=True)
class FleetOptions:
    mode: str = shared(WORLD["mode"])  # the SHARED options first
    rate: float = shared(WORLD["rate"], "HZ")
    timeout: float = shared(WORLD["timeout"], "S")
    startup_timeout: float = shared(WORLD["startup_timeout"], "S")
    record_trajectory: bool = shared(WORLD["record_trajectory"])
    domain_id: int | None = option(
        None, "ROS domain id (default: a free one of 1..100)", "ID", kind=int, optional=True, low=0, high=232
    )
    namespace: str = option(
        "", "run every node and topic under /NS (e.g. fleet_a: /fleet_a/clock, /fleet_a/bob_0/pose); with "
        "--domain-id, fleets in distinct namespaces share that domain", "NS",
    )  # fmt: skip
    agents_per_process: int = option(0, "agent nodes per process (0: 1 up to 10 buoys, else 10)", "M", low=0)
    restart: bool = option(False, "restart agent processes that die (their buoys rejoin with empty memory)")
    max_restarts: int = option(3, "restarts per agent process", "R", low=0)
    transport: str = option(
        "profile", "profile: a Fast DDS profile per process (participant id, SHM segment sized from the fleet); "
        "builtin-shm: FASTDDS_BUILTIN_TRANSPORTS=SHM (default 512 KiB segment, probed ids), to compare",
        choices=TRANSPORTS,
    )  # fmt: skip
    hosts: str = option(
        "single", "single: every process on this host, over shared memory; netns: a rehearsal of buoys at sea, "
        "each agent process on a host of its own (a network namespace; needs root), the world, targets and "
        "metrics on one more, UDP only with discovery by initial peers", choices=HOSTS,
    )  # fmt: skip
    spawn_gap: float | None = option(
        None, "seconds between two process starts (default: 0 with the per-process profiles, whose explicit "
        f"participant ids leave nothing to race on; {SPAWN_GAP_S} with --transport builtin-shm)", "S",
        unit="s", kind=float, optional=True, low=0.0, high=10.0,
    )  # fmt: skip
    drivers: str = option(
        "none", "none: the world speaks to each agent in its own terms (pose, detections, cmd_vel in map); sim: "
        "every buoy runs its whole chain (GPS, sensor and drive bridges and the safety gate, bob_buoy) and the "
        "world plays its GPS (NavSatFix about the datum 0, 0), IMU, contact sensor and drive (bob_sim.ros.buoy_host)",
        choices=DRIVERS,
    )  # fmt: skip
    tolerate_lost: bool = option(
        False, "accept a run in which nodes were lost while their processes were alive (default: exit 1)"
    )
    record: bool = option(False, "record the run as a rosbag2 bag in <run>/bag")
    storage: str = option("sqlite3", "the storage of --record's bag", choices=STORAGES)
    view: int | None = option(
        None, "serve the live browser view on http://127.0.0.1:PORT/ (without PORT: a free port)", "PORT", 0,
        kind=int, optional=True, low=0, high=65535,
    )  # fmt: skip
    markers: bool = option(False, "publish /swarm/markers (RViz) from a markers node")
    markers_repulsion: bool = option(
        False, "the markers also draw each buoy's repulsion radius, as its agent reports it on /diagnostics "
        "(implies --markers)",
    )  # fmt: skip
    out: str = option("", "run directory (default: results/fleet-<time>-d<domain>)", "DIR")
    json: bool = option(False, "print the result as one JSON object")

    def __post_init__(self) -> None:
        try:
            check_fields(self)
        except ParameterError as error:
            raise ParameterError(flag(error.name), error.value, error.allowed) from None
        object.__setattr__(self, "namespace", topics.fleet_namespace(self.namespace, "--namespace"))

    @property
    def wants_markers(self) -> bool:
        """Whether the run has a markers node (`--markers`, or `--markers-repulsion` alone)."""
        return self.markers or self.markers_repulsion

    @property
    def spawn_gap_s(self) -> float:
        """--spawn-gap, or its default: none where every process has its participant id (the profiles)."""
        return default_spawn_gap(self.transport != "builtin-shm") if self.spawn_gap is None else self.spawn_gap

    @property
    def out_dir(self) -> Path | None:
        return Path(self.out) if self.out else None

    def world_settings(self) -> WorldSettings:
        """The world node's settings that these options set (the rest: bob_sim.ros.fleet.files)."""
        return WorldSettings(**{name: getattr(self, name) for name in SHARED})

    def recorder_parameters(self) -> dict[str, object]:
        """What the recorder's parameters (params.yaml, /recorder) take from these options."""
        return {"storage": self.storage}


OPTIONS = params_of(FleetOptions)


def flag(name: str) -> str:
    """The command-line option of a field: --startup-timeout for startup_timeout."""
    return "--" + name.replace("_", "-")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """bob-fleet's options, from the table."""
    forms = {f.name: f.metadata for f in dataclasses.fields(FleetOptions)}
    for name, spec in OPTIONS.items():
        form = forms[name]
        if spec.type is bool:
            parser.add_argument(flag(name), action="store_true", help=spec.description)
            continue
        given = {"choices": spec.choices} if spec.choices else {"type": spec.type, "metavar": form["metavar"]}
        if form["const"] is not None:
            given |= {"nargs": "?", "const": form["const"]}
        default = "" if spec.default in (None, "") or "default:" in spec.description else f"; default {spec.default}"
        parser.add_argument(flag(name), default=spec.default, help=spec.help + default, **given)


def from_args(args: argparse.Namespace) -> FleetOptions:
    """The typed options of parsed arguments (ParameterError naming the option if one is out of range)."""
    return FleetOptions(**{name: getattr(args, name) for name in OPTIONS})


def launch_argv(name: str, value: str) -> list[str]:
    """bob-fleet's arguments for launch argument `name` (an option's field name) set to `value`: none for
    "" (bob-fleet's default applies), the flag for a true flag (true, 1 or yes)."""
    if value == "":
        return []
    if OPTIONS[name].type is bool:
        return [flag(name)] if value.lower() in ("true", "1", "yes") else []
    return [flag(name), value]


def check_environment(options: FleetOptions) -> None:
    """ParameterError for options this machine or the other options cannot run: --hosts netns without root
    or with --transport builtin-shm or --view, a --view port in use, --record into an existing bag."""
    if options.hosts == "netns":
        netns.check_available()
        if options.transport != "profile":
            raise ParameterError("--transport", options.transport, "profile with --hosts netns (UDP between hosts)")
        if options.view is not None:
            raise ParameterError(
                "--view", options.view, "not given with --hosts netns (the page would be inside a namespace)"
            )
    if options.view:
        with socket.socket() as probe:
            try:
                probe.bind(("127.0.0.1", options.view))
            except OSError as error:
                allowed = f"a free TCP port on 127.0.0.1 ({error.strerror})"
                raise ParameterError("--view", options.view, allowed) from None
    if options.record and options.out_dir is not None and (options.out_dir / "bag").exists():
        raise ParameterError("--out", options.out, "a run directory without a bag/ (--record never overwrites)")
