"""Faults survived on a real fleet: a lossy, delayed link; an agent restarted; a dead world or metrics node."""

import json
from pathlib import Path

import pytest
from conftest import batch_result, kill_mid_run, process_gone, run_fleet, start_fleet

SMALL = ["--agents", "8", "--k", "3", "--arena", "10", "--seed", "4"]


def test_a_lossy_delayed_link_is_seeded_and_changes_the_run(tmp_path: Path) -> None:
    lossy = ["--steps", "400", "--link-loss", "0.3", "--link-delay", "2"]
    first = run_fleet(tmp_path / "a", *SMALL, *lossy)
    again = run_fleet(tmp_path / "b", *SMALL, *lossy)
    assert first["ok"] and first["dead_nodes"] == [] and first["link"] == {"loss": 0.3, "delay": 2}
    assert (first["xi"], first["theta"]) == (again["xi"], again["theta"])  # lockstep + seeded link: reproducible
    perfect = batch_result({"agents": 8, "k": 3, "arena": 10.0, "seed": 4, "steps": 400})
    assert (first["xi"], first["theta"]) != (perfect.xi_per_replica()[0], perfect.theta_per_replica()[0])


def test_a_killed_agent_is_restarted_and_rejoins(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    args = [*SMALL, "--steps", "3000", "--timeout", "1", "--restart"]
    _, result = kill_mid_run(start_fleet(run_dir, *args), run_dir, "bob_2", after=1.0, status=0)
    assert result["ok"] and result["steps"] == 3000
    assert [r["process"] for r in result["restarts"]] == ["bob_2"] and result["restarts"][0]["exit_status"] == -9
    [dead] = result["dead_nodes"]
    [rejoined] = result["rejoined_nodes"]
    assert dead["node"] == rejoined["node"] == "bob_2" and 0 < dead["step"] < rejoined["step"] < 3000
    assert (run_dir / "logs" / "bob_2.restart1.log").is_file()


@pytest.mark.parametrize("victim", ["world", "metrics"])
def test_a_dead_world_or_metrics_node_stops_the_run_and_keeps_what_was_recorded(tmp_path: Path, victim) -> None:
    run_dir = tmp_path / "run"
    info, result = kill_mid_run(start_fleet(run_dir, *SMALL, "--steps", "1000000"), run_dir, victim, 1.5, status=1)
    assert not result["ok"] and f"{victim} process exited" in result["failure"]
    assert result["steps"] > 0 and result["xi"] is not None
    assert all(process_gone(p["pid"]) for p in info["processes"].values())
    survivor = "metrics" if victim == "world" else "world"
    summary = json.loads((run_dir / f"{survivor}.json").read_text())
    assert summary["steps"] > 0
