"""Faults survived on a real fleet: a lossy, delayed link; an agent restarted; a dead world or metrics node."""

import json
from pathlib import Path

import pytest
from conftest import batch_result, kill_mid_run, process_gone, run_fleet, start_fleet

from bob_metrics.metrics import theta, xi
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import load_scenario

SMALL = ["--agents", "8", "--k", "3", "--arena", "10", "--seed", "4"]


def test_a_lossy_delayed_link_is_the_models_radio_and_changes_the_run(tmp_path: Path) -> None:
    lossy = ["--steps", "400", "--link-loss", "0.3", "--link-delay", "2", "--set", "radio.max_age=2"]
    first = run_fleet(tmp_path / "a", *SMALL, *lossy)
    assert first["ok"] and first["dead_nodes"] == []
    assert first["config"]["radio"] == {"range": None, "loss": 0.3, "delay": 2, "max_age": 2}
    overrides = {"agents": 8, "k": 3, "arena": 10.0, "seed": 4, "steps": 400}
    model = ReferenceWorld(
        load_scenario("evasive", {**overrides, "radio.loss": 0.3, "radio.delay": 2, "radio.max_age": 2})
    )
    records = [model.step() for _ in range(400)]
    covered, tracking = sum(sum(r.covered) for r in records), sum(sum(r.tracking) for r in records)
    assert (first["xi"], first["theta"]) == (xi(covered, 400, 1), theta(tracking, 400, 8))  # the reference engine's
    perfect = batch_result(overrides)
    assert (first["xi"], first["theta"]) != (perfect.xi_per_replica()[0], perfect.theta_per_replica()[0])


def test_a_killed_agent_is_restarted_and_rejoins(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    args = [*SMALL, "--steps", "3000", "--timeout", "3", "--restart"]  # 1 s lost live nodes under load
    _, result = kill_mid_run(start_fleet(run_dir, *args), run_dir, "bob_2", after=1.0, status=0)
    assert result["ok"] and result["steps"] == 3000
    assert [r["process"] for r in result["restarts"]] == ["bob_2"] and result["restarts"][0]["exit_status"] == -9
    [dead] = result["dead_nodes"]
    [rejoined] = result["rejoined_nodes"]
    assert dead["node"] == rejoined["node"] == "bob_2" and 0 < dead["step"] < rejoined["step"] < 3000
    assert dead["cause"] == "exited" and result["lost_nodes"] == []
    assert (run_dir / "logs" / "bob_2.restart1.log").is_file()
    world_log = (run_dir / "logs" / "world.log").read_text()  # the world's rclpy logger (also on /rosout)
    assert f"bob_2 declared dead at step {dead['step']}" in world_log
    assert f"bob_2 rejoined at step {rejoined['step']}" in world_log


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
