"""The command line of each process of a fleet run (`python -m <program> --ros-args ...`).

Every node reads params.yaml; in a fleet namespace /NS the world, metrics, recorder and viewers run in
/NS, each buoy in /NS/bob_<i> and each target in /NS/target_<m>, and every process remaps the
fleet-wide names (/clock -> /NS/clock, ...: bob_interfaces.topics). Which processes print events on
stdout for bob-fleet to read: `PIPED`.
"""

import sys
from pathlib import Path

from bob_interfaces import topics
from bob_sim.ros.fleet.layout import Kind, Planned
from bob_sim.ros.fleet.options import FleetOptions

PIPED = {Kind.WORLD, Kind.METRICS, Kind.VIEW}  # their stdout carries events (bob_interfaces.events)
PROGRAMS = {
    Kind.WORLD: "bob_sim.ros.world_node.node",
    Kind.METRICS: "bob_metrics.ros.node",
    Kind.VIEW: "bob_sim.ros.viewers.view",
    Kind.MARKERS: "bob_sim.ros.viewers.markers",
    Kind.TARGET: "bob_target.ros.node",
    Kind.RECORDER: "bob_sim.ros.recorder.node",
}
AGENT = "bob_agent.ros.node"  # a buoy alone in its process
AGENT_HOST = "bob_sim.ros.fleet.agent_host"  # several buoys in one process
BUOY_HOST = "bob_sim.ros.buoy_host.host"  # whole buoys with simulated drivers (--drivers sim)
GATE_RATE_HZ = 1.0  # realtime --drivers sim: each gate sends its override once a step of sim time on its own


def command(process: Planned, options: FleetOptions, params: Path, scenario_file: Path) -> list[str]:
    """The command line of `process` (`params`: the run's params.yaml; `scenario_file`: its scenario.yaml)."""
    fleet = options.namespace
    remaps = topics.remap_arguments(fleet)
    at_root = [*remaps, *(["-r", f"__ns:={fleet}"] if fleet else [])]  # the nodes at the fleet's root
    python, kind = [sys.executable, "-m"], process.kind
    if kind is Kind.VIEW:
        view = ["-p", f"scenario_file:={scenario_file}", "-p", f"port:={options.view}"]
        return [*python, PROGRAMS[kind], "--ros-args", *view, *at_root]
    if kind is Kind.MARKERS:
        markers = ["-p", f"scenario_file:={scenario_file}", "-p", f"repulsion:={int(options.markers_repulsion)}"]
        return [*python, PROGRAMS[kind], "--ros-args", *markers, *at_root]
    ros = ["--ros-args", "--params-file", str(params)]
    if kind is Kind.TARGET:
        return [*python, PROGRAMS[kind], *ros, *remaps, "-r", f"__ns:={topics.target_namespace(process.ids[0], fleet)}"]
    if kind is Kind.AGENTS and options.drivers == "sim":
        host = ["--ids", ",".join(map(str, process.ids))] + ["--namespace", fleet] * bool(fleet)
        rate = GATE_RATE_HZ if options.mode == "realtime" else 0.0  # lockstep: the gates answer the agents only
        return [*python, BUOY_HOST, *host, "--gate-rate", str(rate), *ros, *remaps]
    if kind is Kind.AGENTS and len(process.ids) == 1:
        return [*python, AGENT, *ros, *remaps, "-r", f"__ns:={topics.buoy_namespace(process.ids[0], fleet)}"]
    if kind is Kind.AGENTS:
        host = ["--ids", ",".join(map(str, process.ids))] + ["--namespace", fleet] * bool(fleet)
        return [*python, AGENT_HOST, *host, *ros, *remaps]
    return [*python, PROGRAMS[kind], *ros, *at_root]
