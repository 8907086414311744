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
from conftest import PY, batch_result, domain_env, kill_mid_run, process_gone, run_fleet, start_fleet, wait_for_json

from bob_sim.engine.batch import BatchSimulation
from bob_sim.ros import orchestrator
from bob_sim.scenario import load_scenario

MIXED = ["--agents", "16", "--fast", "5", "--k", "4", "--k-fast", "3", "--targets", "2", "--arena", "10"]
MIXED_OVERRIDES = {"agents": 16, "fast": 5, "k": 4, "k_fast": 3, "targets.count": 2, "arena": 10.0}


def test_lockstep_trajectory_equals_the_batch_simulator(tmp_path: Path) -> None:
    result = run_fleet(tmp_path / "run", *MIXED, "--steps", "300", "--seed", "5", "--record-trajectory")
    assert result["ok"] and result["steps"] == 300 and result["dead_nodes"] == []
    recorded = np.load(tmp_path / "run" / "trajectory.npz")["positions"]
    assert recorded.shape == (300, 16 + 2, 2)
    sim = BatchSimulation(load_scenario("evasive", {**MIXED_OVERRIDES, "steps": 300, "seed": 5}), replicas=1)
    for t in range(300):
        sim.advance(1)
        agents = np.stack([sim.agents["x"][0], sim.agents["y"][0]], axis=1)
        targets = np.stack([sim.targets["x"][0], sim.targets["y"][0]], axis=1)
        assert np.array_equal(recorded[t], np.concatenate([agents, targets])), f"positions differ at step {t + 1}"
    assert result["xi"] == sim.xi_per_replica()[0] and result["theta"] == sim.theta_per_replica()[0]
    assert 0 < result["xi"] < 1 and 0 < result["theta"] < 1  # the run did track: the comparison bites


@pytest.mark.parametrize(("agents", "fast"), [(50, 15), (100, 30)])
def test_the_fleet_sizes_we_ship_run_grouped_and_equal_the_batch_simulator(tmp_path: Path, agents, fast) -> None:
    result = run_fleet(tmp_path / "run", "--agents", str(agents), "--fast", str(fast), "--steps", "60", "--seed", "2")
    assert result["ok"] and result["agents_per_process"] == 10 and result["processes"] == agents // 10 + 3
    reference = batch_result({"agents": agents, "fast": fast, "steps": 60, "seed": 2})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_twenty_five_buoys_one_process_each(tmp_path: Path) -> None:
    args = ["--agents", "25", "--fast", "8", "--steps", "60", "--seed", "6", "--agents-per-process", "1"]
    result = run_fleet(tmp_path / "run", *args)
    assert result["ok"] and result["processes"] == 25 + 3 and result["agents_per_process"] == 1
    reference = batch_result({"agents": 25, "fast": 8, "steps": 60, "seed": 6})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_handshake_waits_for_a_late_node(tmp_path: Path) -> None:
    """bob_1 is frozen for 3 s after spawning: the world must wait for it, and lose nothing."""

    class LateNode(orchestrator.FleetRun):
        def start(self, params: Path) -> None:
            super().start(params)
            late = next(c for c in self.children if c.name == "bob_1")
            os.kill(late.pid, signal.SIGSTOP)
            threading.Timer(3.0, os.kill, (late.pid, signal.SIGCONT)).start()

    args = orchestrator.build_parser().parse_args(
        ["--agents", "4", "--k", "2", "--arena", "8", "--steps", "150", "--out", str(tmp_path / "run"), "--json"]
    )
    scenario = orchestrator.scenario_from(args)
    lease = orchestrator.DomainLease()
    try:
        assert LateNode(scenario, args, lease.domain_id).run() == 0
    finally:
        lease.release()
    result = json.loads((tmp_path / "run" / "run.json").read_text())
    # frozen 3 s from spawn; the world starts within a second of its own spawn, and normally is ready in 0.3 s
    assert result["ok"] and result["startup_s"] >= 2.0 and result["dead_nodes"] == []
    reference = batch_result({"agents": 4, "k": 2, "arena": 8.0, "steps": 150})
    assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]


def test_an_agent_killed_mid_run_is_declared_dead_and_the_run_completes(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, "--agents", "6", "--k", "2", "--arena", "8", "--steps", "1500", "--timeout", "2")
    _, result = kill_mid_run(fleet, run_dir, "bob_2", after=1.0, status=0)
    assert result["ok"] and result["steps"] == 1500
    assert [d["node"] for d in result["dead_nodes"]] == ["bob_2"]
    assert 0 < result["dead_nodes"][0]["step"] < 1500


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
