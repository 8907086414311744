"""bob-fleet's options, as parsed (bob_sim.ros.fleet.options): which processes a run starts."""

from bob_sim.ros.fleet import cli, layout
from bob_sim.ros.fleet.processes import SPAWN_GAP_S


def test_markers_repulsion_alone_starts_the_markers_process() -> None:
    for extra, has_markers in (([], False), (["--markers"], True), (["--markers-repulsion"], True)):
        names = layout.process_names(*cli.prepare(["--agents", "3", "--k", "2", *extra]))
        assert ("markers" in names) is has_markers, (extra, names)


def test_processes_start_without_a_gap_only_where_participant_ids_are_explicit() -> None:
    def gap(*extra: str) -> float:
        return cli.prepare(["--agents", "3", "--k", "2", *extra])[1].spawn_gap_s

    assert gap() == 0.0  # the per-process profiles: nothing to race on
    assert gap("--transport", "builtin-shm") == SPAWN_GAP_S > 0  # probed ids: spaced starts
    assert gap("--transport", "builtin-shm", "--spawn-gap", "0") == 0.0
    assert gap("--spawn-gap", "1.5") == 1.5
