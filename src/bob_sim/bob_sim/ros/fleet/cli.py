"""`bob-fleet`: run the BoB fleet as ROS 2 processes (the world, metrics, targets and agents) on a scenario.

    bob-fleet --agents 50 --fast 15 --k 14 --steps 500        # lockstep: equals `bob-sim run`, bit for bit
    bob-fleet --mode realtime --rate 10 --view                  # on the wall clock, watched in a browser

The run gets its own ROS domain id (leased, bob_sim.ros.fleet.domain) and directory (--out); the options
are bob_sim.ros.fleet.options' table and the scenario shortcuts; the run itself is bob_sim.ros.fleet.run.
`--namespace NS` pushes every topic and node of the run under /NS (bob_interfaces.topics); with
`--domain-id`, runs in distinct namespaces share that domain.
"""

import argparse
import sys

from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet import layout, options
from bob_sim.ros.fleet.dds_profile import MAX_PARTICIPANTS
from bob_sim.ros.fleet.domain import DomainLease
from bob_sim.ros.fleet.options import FleetOptions
from bob_sim.ros.fleet.run import FleetRun
from bob_sim.ros.world_node.settings import check_fleet
from bob_sim.scenario import Scenario
from bob_sim.scenario.shortcuts import add_scenario_options, scenario_from


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bob-fleet", description="Run the BoB fleet as ROS 2 processes.")
    add_scenario_options(parser)
    options.add_arguments(parser)
    return parser


def prepare(argv: list[str] | None) -> tuple[Scenario, FleetOptions]:
    """The scenario and the typed options of bob-fleet's arguments, checked (ParameterError naming the
    option; argparse exits 2 on a malformed one); the scenario runs options.DEFAULT_STEPS unless told."""
    args = build_parser().parse_args(argv)
    fleet_options = options.from_args(args)
    if args.steps is None:
        args.steps = options.DEFAULT_STEPS
    scenario = check_fleet(scenario_from(args))
    options.check_environment(fleet_options)
    layout.check_process_count(scenario, fleet_options)
    return scenario, fleet_options


def main(argv: list[str] | None = None) -> int:
    try:
        scenario, fleet_options = prepare(argv)
        lease = DomainLease(fleet_options.domain_id, fleet_options.namespace)
        participants = lease.participant_ids(len(layout.plan(scenario, fleet_options)), MAX_PARTICIPANTS)
    except ParameterError as error:
        print(f"bob-fleet: error: {error}", file=sys.stderr)
        return 2
    try:
        return FleetRun(scenario, fleet_options, lease.domain_id, participants, lease).run()
    finally:
        lease.release()


if __name__ == "__main__":
    sys.exit(main())
