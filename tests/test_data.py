"""The result rows in data/: every figure's rows are complete, so `bob-sim reproduce --resume` over them runs
nothing and only re-analyses (the figures and reports read them from there)."""

from pathlib import Path

import pytest

from bob_sim.experiments import figures as registry
from bob_sim.experiments.campaign import pending, stored_replicas

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.mark.parametrize("mode", ["full", "quick"])
def test_resume_over_the_stored_rows_runs_nothing(mode: str) -> None:
    out = DATA / f"runs-{mode}"
    for figure in registry.FIGURES:
        replicas = stored_replicas(out / figure.name)  # the --replicas the rows were made with
        assert replicas is not None, f"{figure.name} has no rows in {out}"
        made = figure.with_replicas(replicas)
        assert pending(made, mode == "quick", 0, out) == 0, f"{figure.name} in {out} is incomplete"


def test_a_figure_without_rows_has_all_its_runs_pending(tmp_path: Path) -> None:
    figure = registry.select("split-k")[0]
    grid_runs, _ = figure.runs(quick=True)
    assert pending(figure, True, 0, tmp_path) == grid_runs  # no rows: nothing held out yet, the grid to run
