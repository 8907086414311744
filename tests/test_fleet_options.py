"""bob-fleet's watching options, as parsed (bob_sim.ros.fleet_options): which processes a run starts."""

from bob_sim.ros import orchestrator


def test_markers_repulsion_alone_starts_the_markers_process() -> None:
    for extra, has_markers in (([], False), (["--markers"], True), (["--markers-repulsion"], True)):
        args = orchestrator.build_parser().parse_args(["--agents", "3", "--k", "2", *extra])
        names = orchestrator.process_names(orchestrator.scenario_from(args), args)
        assert ("markers" in names) is has_markers, (extra, names)
