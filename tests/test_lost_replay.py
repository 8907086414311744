"""`bob-sim lost-runs`: a lost run replayed is the same run as its row, and a forged row is caught."""

import json
from pathlib import Path

import numpy as np
import pytest

from bob_sim.cli import main
from bob_sim.experiments.lost_replay import longest_unseen, replay_figure
from bob_sim.experiments.sweep import ROWS_JSONL, run_sweep


def test_the_longest_unseen_stretch() -> None:
    assert longest_unseen(np.array([False, True, True, False, True, True, True, False])) == (4, 3)
    assert longest_unseen(np.array([False, False])) == (0, 0)
    assert longest_unseen(np.array([True, True])) == (0, 2)


@pytest.fixture
def sparse_sweep(tmp_path: Path) -> Path:
    """A figure directory whose grid has one point: 5 agents in a large arena (Xi near 0), 4 replicas, with three
    of the rows made to look like a good point (Xi 0.5) so that the one left true is lost."""
    figure = tmp_path / "runs" / "sparse"
    overrides = {"fleet.agents": 5, "fleet.k": 2, "world.arena": 40.0, "run.steps": 400, "run.window": 100}
    rows = run_sweep("evasive", overrides, [{"fleet.k": 2}], 4, figure, workers=1, compact=True)
    true = rows[0]
    forged = [{**r, "xi": 0.5} for r in rows[1:]]
    (figure / ROWS_JSONL).write_text("".join(json.dumps(r) + "\n" for r in [true, *forged]))
    return figure


def test_a_lost_run_replays_to_the_same_run(sparse_sweep: Path) -> None:
    records = list(replay_figure(sparse_sweep.parent, "sparse", window=20))
    assert len(records) == 1 and records[0]["replica"] == 0 and records[0]["part"] == "grid"
    record = records[0]
    assert record["median_xi"] == pytest.approx(0.5) and record["seed"] == 0 and record["version"]
    assert 0 <= record["unseen_from_step"] < 400 and record["unseen_steps"] % 100 == 0
    assert 0.0 <= record["held_share"] <= 1.0 and record["config"]["world.arena"] == 40.0


def test_a_row_that_is_not_its_run_is_refused(sparse_sweep: Path) -> None:
    rows = [json.loads(line) for line in (sparse_sweep / ROWS_JSONL).read_text().splitlines()]
    rows[0]["xi"] = rows[0]["xi"] / 2 + 1e-3  # still lost, but not what the run gives
    (sparse_sweep / ROWS_JSONL).write_text("".join(json.dumps(r) + "\n" for r in rows))
    with pytest.raises(RuntimeError, match="not the same run"):
        list(replay_figure(sparse_sweep.parent, "sparse", window=20))


def test_the_command_names_unknown_figures(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["lost-runs", "verdicts", "nonsense", "--runs", str(tmp_path)]) == 2
    assert "k-sweep" in capsys.readouterr().err
