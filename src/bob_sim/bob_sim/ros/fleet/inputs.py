"""The input files of a fleet run (scenario.yaml, params.yaml) from bob-fleet's options, without running it.

For launch files (bob_bringup's fleet.launch.py) that start the nodes themselves: the files are the
ones bob-fleet writes (bob_sim.ros.fleet.files), so a launched fleet runs the same scenario with the
same parameters as `bob-fleet` with the same options.
"""

import os
from pathlib import Path

from bob_sim.ros.fleet import cli, files
from bob_sim.ros.fleet.dds_profile import PROFILES_VARIABLE, segment_bytes, write_profile
from bob_sim.ros.fleet.run import run_directory
from bob_sim.scenario import Scenario


def write_fleet_inputs(argv: list[str]) -> tuple[Path, Path, Scenario]:
    """Parse `argv` as bob-fleet options and write the run's inputs; (run directory, params.yaml, scenario).

    Raises ParameterError (or exits 2, as argparse does) for bad options."""
    scenario, options = cli.prepare(argv)
    run_dir = run_directory(options, int(os.environ.get("ROS_DOMAIN_ID", "0")))
    nodes = files.node_parameters(
        scenario, options.world_settings(), run_dir, options.record, options.recorder_parameters(), options.namespace
    )
    return run_dir, files.write_fleet_inputs(scenario, run_dir, nodes), scenario


def launch_profiles(run_dir: Path, names: list[str], scenario: Scenario) -> dict[str, dict[str, str]]:
    """Process name -> the environment that gives it its own Fast DDS profile, as bob-fleet does: shared
    memory only, participant id = its index in `names` (one node per process, as a launch starts them),
    the world's segment sized from the fleet."""
    environments = {}
    for participant, name in enumerate(names):
        segment = segment_bytes(name, scenario.agents, scenario.target_count, 1)
        environments[name] = {PROFILES_VARIABLE: str(write_profile(run_dir / "dds", name, participant, segment))}
    return environments
