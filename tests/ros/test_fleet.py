"""The fleet as real ROS 2 processes over DDS: lockstep equals the batch simulator, sizes we ship,
readiness, faults, isolation and shutdown."""

import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import (
    PY,
    batch_result,
    domain_env,
    kill_mid_run,
    process_gone,
    run_fleet,
    run_fleet_as,
    start_fleet,
    wait_for_json,
)

from bob_sim.engine.batch import BatchSimulation
from bob_sim.ros.fleet import processes, run
from bob_sim.scenario import load_scenario

MIXED = ["--agents", "16", "--fast", "5", "--k", "4", "--k-fast", "3", "--targets", "2", "--arena", "10"]
MIXED_OVERRIDES = {"agents": 16, "fast": 5, "k": 4, "k_fast": 3, "targets.count": 2, "arena": 10.0}


def assert_trajectory_equals_batch(run_dir: Path, overrides: dict, agents: int, targets: int) -> BatchSimulation:
    """Every recorded step's positions equal the batch engine's, bit for bit; the batch simulation."""
    steps = overrides["steps"]
    recorded = np.load(run_dir / "trajectory.npz")["positions"]
    assert recorded.shape == (steps, agents + targets, 2)
    sim = BatchSimulation(load_scenario("evasive", overrides), replicas=1)
    for t in range(steps):
        sim.advance(1)
        agents_xy = np.stack([sim.agents["x"][0], sim.agents["y"][0]], axis=1)
        targets_xy = np.stack([sim.targets["x"][0], sim.targets["y"][0]], axis=1)
        assert np.array_equal(recorded[t], np.concatenate([agents_xy, targets_xy])), f"positions differ at step {t + 1}"
    return sim


def test_lockstep_trajectory_equals_the_batch_simulator(tmp_path: Path) -> None:
    result = run_fleet(tmp_path / "run", *MIXED, "--steps", "300", "--seed", "5", "--record-trajectory")
    assert result["ok"] and result["steps"] == 300 and result["dead_nodes"] == []
    sim = assert_trajectory_equals_batch(tmp_path / "run", {**MIXED_OVERRIDES, "steps": 300, "seed": 5}, 16, 2)
    assert result["xi"] == sim.xi_per_replica()[0] and result["theta"] == sim.theta_per_replica()[0]
    assert 0 < result["xi"] < 1 and 0 < result["theta"] < 1  # the run did track: the comparison bites


def test_a_hundred_buoys_in_lockstep_equal_the_batch_simulator_bit_for_bit(tmp_path: Path) -> None:
    """N = 100: one step's inboxes (100 x 99 beacon rows) exceed Fast DDS's default 512 KiB segment, so
    this holds only with the world's segment sized from the fleet."""
    args = ["--agents", "100", "--fast", "30", "--steps", "25", "--seed", "2", "--record-trajectory"]
    result = run_fleet(tmp_path / "run", *args)
    assert result["ok"] and result["steps"] == 25 and result["dead_nodes"] == []
    assert result["agents_per_process"] == 10 and result["processes"] == 100 // 10 + 3
    profile = (tmp_path / "run" / "dds" / "world.xml").read_text()
    segment = int(profile.split("<segment_size>")[1].split("<")[0])
    assert segment >= 100 * 99 * 9 * 8 > 512 * 1024
    overrides = {"agents": 100, "fast": 30, "steps": 25, "seed": 2}
    sim = assert_trajectory_equals_batch(tmp_path / "run", overrides, 100, 1)
    assert result["xi"] == sim.xi_per_replica()[0] and result["theta"] == sim.theta_per_replica()[0]


def test_fifty_buoys_run_grouped_and_equal_the_batch_simulator(tmp_path: Path) -> None:
    result = run_fleet(tmp_path / "run", "--agents", "50", "--fast", "15", "--steps", "60", "--seed", "2")
    assert result["ok"] and result["agents_per_process"] == 10 and result["processes"] == 50 // 10 + 3
    reference = batch_result({"agents": 50, "fast": 15, "steps": 60, "seed": 2})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_twenty_five_buoys_one_process_each(tmp_path: Path) -> None:
    args = ["--agents", "25", "--fast", "8", "--steps", "60", "--seed", "6", "--agents-per-process", "1"]
    result = run_fleet(tmp_path / "run", *args)
    assert result["ok"] and result["processes"] == 25 + 3 and result["agents_per_process"] == 1
    reference = batch_result({"agents": 25, "fast": 8, "steps": 60, "seed": 6})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_handshake_waits_for_a_late_node(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """bob_1 is frozen from its spawn (before it can say hello) for 3 s: the world must wait for it, and
    lose nothing."""

    def spawn(name: str, *rest):
        child = processes.spawn(name, *rest)  # returns after the spawn gap: far too soon for a hello
        if name == "bob_1":
            os.kill(child.pid, signal.SIGSTOP)
            threading.Timer(3.0, os.kill, (child.pid, signal.SIGCONT)).start()
        return child

    monkeypatch.setattr(run, "spawn", spawn)
    argv = ["--agents", "4", "--k", "2", "--arena", "8", "--steps", "150", "--out", str(tmp_path / "run"), "--json"]
    assert run_fleet_as(run.FleetRun, argv)[0] == 0
    result = json.loads((tmp_path / "run" / "run.json").read_text())
    # the world is normally ready 0.3 s after its own start; bob_1 wakes 3 s after its spawn
    assert result["ok"] and result["startup_s"] >= 2.0 and result["dead_nodes"] == []
    reference = batch_result({"agents": 4, "k": 2, "arena": 8.0, "steps": 150})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_an_agent_killed_mid_run_is_declared_dead_and_the_run_completes(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, "--agents", "6", "--k", "2", "--arena", "8", "--steps", "1500", "--timeout", "3")
    _, result = kill_mid_run(fleet, run_dir, "bob_2", after=1.0, status=0)
    assert result["ok"] and result["steps"] == 1500
    assert [d["node"] for d in result["dead_nodes"]] == ["bob_2"]
    assert 0 < result["dead_nodes"][0]["step"] < 1500
    assert result["dead_nodes"][0]["cause"] == "exited" and result["dead_nodes"][0]["exit_status"] == -9
    assert result["lost_nodes"] == []


@pytest.mark.parametrize("tolerate", [False, True])
def test_a_live_agent_that_goes_unheard_is_lost_and_fails_the_run_unless_tolerated(tmp_path: Path, tolerate) -> None:
    """bob_2 is stopped (SIGSTOP: alive, silent) past the timeout, then continued: declared dead, it is
    "unheard", not "exited", and the run exits 1 with a line saying so, unless --tolerate-lost. On a loaded
    machine the continued process may fall silent once more while it catches up: each loss is listed in
    dead_nodes, the node once in lost_nodes."""
    run_dir = tmp_path / "run"
    args = ["--agents", "6", "--k", "2", "--arena", "8", "--steps", "800", "--timeout", "3"]
    fleet = start_fleet(run_dir, *args, *(["--tolerate-lost"] if tolerate else []))
    info = wait_for_json(run_dir / "fleet.json")
    time.sleep(0.5)
    pid = info["processes"]["bob_2"]["pid"]
    os.kill(pid, signal.SIGSTOP)
    time.sleep(6.0)  # twice the timeout: a timeout of 1 s had other nodes declared lost on a loaded machine
    os.kill(pid, signal.SIGCONT)
    out, err = fleet.communicate(timeout=300)
    assert fleet.returncode == (0 if tolerate else 1), out[-3000:] + err[-2000:]
    result = json.loads(out)
    assert result["steps"] == 800 and result["lost_nodes"] == ["bob_2"]
    assert {(d["node"], d["cause"]) for d in result["dead_nodes"]} == {("bob_2", "unheard")}
    assert result["ok"] is tolerate
    if not tolerate:
        assert "1 node(s) lost while their processes were alive (bob_2 @" in result["failure"]
        assert "--tolerate-lost" in result["failure"]


def test_malformed_messages_are_dropped_and_counted_without_corrupting_the_run(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    args = ["--agents", "4", "--k", "2", "--arena", "8", "--steps", "2500", "--seed", "3"]
    fleet = start_fleet(run_dir, *args)
    info = wait_for_json(run_dir / "fleet.json")
    inject = subprocess.run(
        [PY, str(Path(__file__).parent / "inject.py")], env=domain_env(info["domain_id"]),
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert inject.returncode == 0, inject.stderr[-2000:]
    out, err = fleet.communicate(timeout=300)
    assert fleet.returncode == 0, out[-3000:] + err[-2000:]
    result = json.loads(out)
    assert result["ok"] and result["dead_nodes"] == []
    rejected = result["rejected"]["world"]
    for reason in ("beacon_bad_shape", "beacon_non_finite", "beacon_sender_mismatch", "cmd_vel_non_finite"):
        assert rejected.get(reason, 0) >= 1, rejected
    reference = batch_result({"agents": 4, "k": 2, "arena": 8.0, "steps": 2500, "seed": 3})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_two_fleets_side_by_side_do_not_interfere(tmp_path: Path) -> None:
    common = ["--agents", "5", "--k", "2", "--arena", "8", "--steps", "400"]
    fleets = [start_fleet(tmp_path / f"run{s}", *common, "--seed", str(s)) for s in (1, 2)]
    results = []
    for fleet in fleets:
        out, err = fleet.communicate(timeout=300)
        assert fleet.returncode == 0, out[-3000:] + err[-2000:]
        results.append(json.loads(out))
    assert results[0]["domain_id"] != results[1]["domain_id"]
    for seed, result in zip((1, 2), results, strict=True):
        reference = batch_result({"agents": 5, "k": 2, "arena": 8.0, "steps": 400, "seed": seed})
        assert result["ok"] and result["xi"] == reference.xi_per_replica()[0]
        assert result["theta"] == reference.theta_per_replica()[0]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_every_process_and_keeps_what_was_recorded(tmp_path: Path, sig: int) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, "--agents", "5", "--k", "2", "--steps", "1000000")
    info = wait_for_json(run_dir / "fleet.json")
    time.sleep(1.5)
    fleet.send_signal(sig)
    out, _ = fleet.communicate(timeout=60)
    assert fleet.returncode == 130
    result = json.loads(out)
    assert not result["ok"] and "interrupted" in result["failure"] and result["steps"] > 0
    pids = [p["pid"] for p in info["processes"].values()]
    assert all(process_gone(pid) for pid in pids)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["steps"] > 0 and not metrics["complete"]
