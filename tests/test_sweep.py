"""`bob-sim sweep`: grids, rows equal to single runs, a real Dask cluster on loopback, kill and resume."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bob_interfaces.validation import ParameterError
from bob_sim.cli import main
from bob_sim.commands.run import simulate
from bob_sim.experiments.grid import parse_axis, points
from bob_sim.scenario import load_scenario

SMALL = ["--agents", "10", "--k", "3", "--arena", "8", "--steps", "1500", "--replicas", "2"]


def table(out: Path) -> list[tuple]:
    """The finished table without timings, in (point, replica) order."""
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    return sorted((r["point"], r["replica"], r["fleet.k"], r["agent.t_mem"], r["xi"], r["theta"]) for r in rows)


def test_grid_axes_and_points() -> None:
    assert parse_axis("k=1:5") == ("fleet.k", [1, 2, 3, 4, 5])
    assert parse_axis("memory=0:50:25") == ("agent.t_mem", [0, 25, 50])
    assert parse_axis("fast=0,15,30") == ("fleet.fast", [0, 15, 30])
    assert parse_axis("targets.policy=evasive,flee") == ("targets.policy", ["evasive", "flee"])
    grid = points([parse_axis("k=1:2"), parse_axis("fast=0,5")])
    assert grid == [
        {"fleet.k": 1, "fleet.fast": 0}, {"fleet.k": 1, "fleet.fast": 5},
        {"fleet.k": 2, "fleet.fast": 0}, {"fleet.k": 2, "fleet.fast": 5},
    ]  # fmt: skip
    for bad in ("k", "k=", "k=5:1", "k=1:5:0", "nothing=1,2", "k=a:b"):
        with pytest.raises(ParameterError):
            parse_axis(bad)


def test_rows_equal_single_runs_and_carry_seed_and_config(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    assert main(["sweep", *SMALL, "--seed", "3", "--grid", "k=2,4", "--grid", "memory=0,10", "--out", str(out)]) == 0
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 4 * 2
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["point", "fleet.k", "agent.t_mem", "replica"] and "config" in header
    for row in rows:
        assert row["seed"] == 3 and row["config"]["fleet"]["k"] == row["fleet.k"] and row["version"]
    for k, t_mem in ((2, 0), (4, 10)):
        single = simulate(load_scenario("evasive", {"agents": 10, "k": k, "t_mem": t_mem, "arena": 8.0,
                                                     "steps": 1500, "replicas": 2, "seed": 3}))  # fmt: skip
        mine = sorted((r for r in rows if r["fleet.k"] == k and r["agent.t_mem"] == t_mem), key=lambda r: r["replica"])
        assert [r["xi"] for r in mine] == single["xi_per_replica"]
        assert [r["theta"] for r in mine] == single["theta_per_replica"]


def test_a_sweep_through_a_real_scheduler_with_two_workers(tmp_path: Path, dask_cluster: str) -> None:
    grid = ["--grid", "k=1:3", "--grid", "memory=0,20"]
    remote, local = tmp_path / "remote", tmp_path / "local"
    assert main(["sweep", *SMALL, *grid, "--scheduler", dask_cluster, "--out", str(remote)]) == 0
    assert main(["sweep", *SMALL, *grid, "--workers", "1", "--out", str(local)]) == 0
    assert len(table(remote)) == 12 and table(remote) == table(local)


def test_a_killed_sweep_resumes_to_the_same_table(tmp_path: Path) -> None:
    grid = ["--grid", "k=1:6", "--grid", "memory=0,5,20"]
    args = ["--agents", "10", "--k", "3", "--arena", "8", "--steps", "20000", "--replicas", "2", *grid]
    out = tmp_path / "interrupted"
    sweep = subprocess.Popen(
        [sys.executable, "-m", "bob_sim.cli", "sweep", *args, "--workers", "2", "--out", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        lines = (out / "results.jsonl").read_text().count("\n") if (out / "results.jsonl").exists() else 0
        if lines >= 5:
            break
        time.sleep(0.1)
    os.killpg(sweep.pid, signal.SIGKILL)
    sweep.wait(timeout=30)
    partial = len(table(out))
    assert 5 <= partial < 36, "the kill must land mid-sweep"
    assert main(["sweep", *args, "--workers", "2", "--out", str(out), "--resume"]) == 0
    whole = tmp_path / "whole"
    assert main(["sweep", *args, "--workers", "2", "--out", str(whole)]) == 0
    assert table(out) == table(whole) and len(table(whole)) == 36
    assert len((out / "results.csv").read_text().splitlines()) == 36 + 1


def test_refuses_to_mix_sweeps(tmp_path: Path, capsys) -> None:
    out = tmp_path / "s"
    assert main(["sweep", *SMALL, "--grid", "k=1,2", "--out", str(out)]) == 0
    assert main(["sweep", *SMALL, "--grid", "k=1,2", "--out", str(out)]) == 2
    assert main(["sweep", *SMALL, "--grid", "k=1,3", "--out", str(out), "--resume"]) == 2
    assert "grid differs" in capsys.readouterr().err
    assert main(["sweep", *SMALL, "--grid", "k=1,20", "--out", str(tmp_path / "t")]) == 2


def test_fresh_replicas_draw_other_keys_and_compact_rows_leave_the_config_to_the_manifest(tmp_path: Path) -> None:
    from bob_sim.engine.batch import BatchSimulation
    from bob_sim.experiments.sweep import run_sweep

    overrides = {"fleet.agents": 10, "fleet.k": 3, "world.arena": 8.0, "run.steps": 1500, "run.seed": 3}
    out = tmp_path / "fresh"
    rows = run_sweep("evasive", overrides, [{"agent.t_mem": 5}], 2, out, workers=1, first_replica=1000, compact=True)
    assert [r["replica"] for r in rows] == [1000, 1001] and all("config" not in r and r["cpu_s"] > 0 for r in rows)
    assert not (out / "results.csv").exists()
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["first_replica"] == 1000 and manifest["config"]["agent"]["t_mem"] == 5
    scenario = load_scenario("evasive", {"agents": 10, "k": 3, "arena": 8.0, "t_mem": 5, "steps": 1500, "seed": 3})
    sim = BatchSimulation(scenario, replicas=2, first_replica=1000)
    sim.advance(1500)
    assert [r["xi"] for r in rows] == sim.xi_per_replica()
    grid_replicas = BatchSimulation(scenario, replicas=2)
    grid_replicas.advance(1500)
    assert grid_replicas.xi_per_replica() != sim.xi_per_replica()
    with pytest.raises(ParameterError, match="first_replica differs"):
        run_sweep("evasive", overrides, [{"agent.t_mem": 5}], 2, out, workers=1, resume=True, compact=True)


def test_a_resume_that_runs_nothing_keeps_the_manifest_as_it_was(tmp_path: Path) -> None:
    from bob_sim.experiments.sweep import run_sweep

    out = tmp_path / "sweep"
    overrides = {"fleet.agents": 6, "world.arena": 6.0, "run.steps": 200}
    run_sweep("evasive", overrides, [{"fleet.k": 2}], 2, out, workers=1, compact=True)
    manifest = json.loads((out / "sweep.json").read_text())
    (out / "sweep.json").write_text(json.dumps({**manifest, "version": "0.1.0+gold"}))
    run_sweep("evasive", overrides, [{"fleet.k": 2}], 2, out, workers=1, resume=True, compact=True)
    assert json.loads((out / "sweep.json").read_text())["version"] == "0.1.0+gold"  # re-analysis only
    run_sweep("evasive", overrides, [{"fleet.k": 2}], 3, out, workers=1, resume=True, compact=True)
    grown = json.loads((out / "sweep.json").read_text())
    assert grown["replicas"] == 3 and grown["version"] != "0.1.0+gold"  # grown: the version that grew it
