"""A lockstep fleet equals the batch engine, bit for bit, with every option of docs/model.md sections 3-4 and 9
at a non-default value at least once: speed rule, the three target policies, the strict counter,
waypoint free motion, k_fast, J = 3, a mixed fleet; the radio's range, loss, delay and held beacons,
noisy and missing sensing, the adaptive k running in the agent nodes, and the split-k options (k_repulsion,
the symmetric network: docs/SPLIT-K.md) (a few small fleets)."""

from pathlib import Path

import numpy as np
import pytest
from conftest import run_fleet

from bob_sim.engine.batch import BatchSimulation
from bob_sim.ros.fleet import cli
from bob_sim.scenario import load_scenario
from bob_sim.scenario.shortcuts import overrides_from

STEPS = 150
FLEETS = {
    "mixed, k_fast, J=3, normalise, strict counter, waypoint free motion": [
        "--agents", "10", "--fast", "3", "--k", "4", "--k-fast", "2", "--targets", "3", "--arena", "8",
        "--set", "speed_rule=normalise", "--set", "counter=strict", "--set", "free_motion=waypoint",
    ],
    "waypoint targets (the non-evasive preset), J=2": [
        "--scenario", "non-evasive", "--agents", "8", "--k", "3", "--targets", "2", "--arena", "7",
    ],
    "flee targets, J=2, non-integer exponents, short memory": [
        "--agents", "8", "--fast", "2", "--k", "3", "--targets", "2", "--arena", "6", "--memory", "3",
        "--set", "policy=flee", "--set", "agent.exponent=5.5", "--set", "targets.exponent=4.5",
    ],
    "radio: range, loss, delay, held beacons": [
        "--agents", "10", "--fast", "3", "--k", "4", "--arena", "8", "--radio-range", "4", "--radio-loss", "0.2",
        "--radio-delay", "2", "--set", "radio.max_age=3",
    ],
    "split k, k_repulsion and the symmetric network": [
        "--agents", "10", "--fast", "3", "--k", "3", "--k-fast", "5", "--arena", "8",
        "--set", "agent.k_repulsion=6", "--set", "agent.network=symmetric",
    ],
    "sensing noise and misses, adaptive k in the agent nodes": [
        "--agents", "10", "--fast", "4", "--k", "4", "--targets", "2", "--arena", "7", "--set", "pose_sigma=0.3",
        "--set", "p_detect=0.7", "--set", "detect_sigma=0.2", "--set", "agent.adapt=anchored",
    ],
}  # fmt: skip


@pytest.mark.parametrize("name", list(FLEETS))
def test_a_lockstep_fleet_equals_the_batch_engine_with_the_option(tmp_path: Path, name: str) -> None:
    args = [*FLEETS[name], "--steps", str(STEPS), "--seed", "11"]
    result = run_fleet(tmp_path / "run", *args, "--record-trajectory")
    assert result["ok"] and result["dead_nodes"] == []
    parsed = cli.build_parser().parse_args(args)
    scenario = load_scenario(parsed.scenario, overrides_from(parsed))
    recorded = np.load(tmp_path / "run" / "trajectory.npz")["positions"]
    sim = BatchSimulation(scenario, replicas=1)
    for t in range(STEPS):
        sim.advance(1)
        expected = np.concatenate([np.stack([s["x"][0], s["y"][0]], axis=1) for s in (sim.agents, sim.targets)])
        assert np.array_equal(recorded[t], expected), f"positions differ at step {t + 1}"
    assert result["xi"] == sim.xi_per_replica()[0] and result["theta"] == sim.theta_per_replica()[0]
    assert 0 < result["theta"] < 1  # agents tracked and searched: the comparison bites
