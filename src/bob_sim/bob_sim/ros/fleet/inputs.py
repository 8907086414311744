"""The input files of a fleet run (scenario.yaml, params.yaml) from bob-fleet's options, without running it.

For launch files (bob_bringup's fleet.launch.py) that start the nodes themselves: the files are the
ones bob-fleet writes (bob_sim.ros.fleet.files), so a launched fleet runs the same scenario with the
same parameters as `bob-fleet` with the same options.
"""

import os
from pathlib import Path

from bob_sim.ros.fleet import files, options, orchestrator
from bob_sim.ros.fleet.dds_profile import PROFILES_VARIABLE, segment_bytes, write_profile
from bob_sim.ros.world_node import settings
from bob_sim.scenario import Scenario
from bob_sim.scenario.shortcuts import scenario_from


def write_fleet_inputs(argv: list[str]) -> tuple[Path, Path, Scenario]:
    """Parse `argv` as bob-fleet options and write the run's inputs; (run directory, params.yaml, scenario).

    Raises ParameterError (or exits 2, as argparse does) for bad options."""
    args = orchestrator.build_parser().parse_args(argv)
    if args.steps is None:
        args.steps = orchestrator.DEFAULT_STEPS
    scenario = settings.check_fleet(scenario_from(args))
    run = orchestrator.FleetRun(scenario, args, int(os.environ.get("ROS_DOMAIN_ID", "0")))
    recorder = options.recorder_parameters(args)
    nodes = files.node_parameters(scenario, run.settings, run.dir, args.record, recorder, run.fleet)
    params = files.write_fleet_inputs(scenario, run.dir, nodes)
    return run.dir, params, scenario


def launch_profiles(run_dir: Path, names: list[str], scenario: Scenario) -> dict[str, dict[str, str]]:
    """Process name -> the environment that gives it its own Fast DDS profile, as bob-fleet does: shared
    memory only, participant id = its index in `names` (one node per process, as a launch starts them),
    the world's segment sized from the fleet."""
    environments = {}
    for participant, name in enumerate(names):
        segment = segment_bytes(name, scenario.agents, scenario.target_count, 1)
        environments[name] = {PROFILES_VARIABLE: str(write_profile(run_dir / "dds", name, participant, segment))}
    return environments
