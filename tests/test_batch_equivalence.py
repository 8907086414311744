"""The compiled batch engine equals the plain per-agent reference engine, step by step, bit for bit."""

import pytest

from bob_sim.engine.batch import BatchSimulation
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import load_scenario

CASES = {
    "evasive preset": ("evasive", {}),
    "mixed fleet, split k, J=2": ("evasive", {"agents": 30, "fast": 10, "k": 8, "k_fast": 5, "targets.count": 2}),
    "J=3, small arena": ("evasive", {"agents": 20, "fast": 5, "k": 6, "targets.count": 3, "arena": 8.0}),
    "t_mem=0": ("evasive", {"agents": 20, "k": 5, "t_mem": 0, "arena": 8.0}),
    "sequential, normalise": (
        "evasive",
        {"agents": 20, "fast": 4, "k": 7, "update_order": "sequential", "speed_rule": "normalise", "arena": 10.0},
    ),
    "strict counter, waypoint free motion, J=2": (
        "evasive",
        {"agents": 25, "k": 6, "counter": "strict", "free_motion": "waypoint", "targets.count": 2, "arena": 10.0},
    ),
    "non-evasive preset": ("non-evasive", {"agents": 25, "arena": 12.0}),
    "flee targets, J=3, non-integer exponent": (
        "evasive",
        {"agents": 15, "k": 4, "policy": "flee", "targets.count": 3, "arena": 6.0, "agent.exponent": 5.5},
    ),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("seed", [1, 2024])
def test_batch_equals_reference_step_by_step(name: str, seed: int) -> None:
    preset, overrides = CASES[name]
    scenario = load_scenario(preset, {**overrides, "seed": seed, "steps": 200})
    reference = ReferenceWorld(scenario)
    batch = BatchSimulation(scenario, replicas=1)
    covered = tracking = 0
    for t in range(1, 201):
        record = reference.step()
        covered += sum(record.covered)
        tracking += sum(record.tracking)
        batch.advance(1)
        assert batch.target_states(0) == reference.targets, f"targets differ at step {t}"
        assert batch.agent_states(0) == reference.agents, f"agents differ at step {t}"
    assert int(batch.win_covered.sum()) == covered
    assert int(batch.win_tracking.sum()) == tracking


def test_every_replica_equals_its_reference_world() -> None:
    scenario = load_scenario("evasive", {"agents": 12, "fast": 3, "k": 4, "arena": 8.0, "steps": 150, "seed": 9})
    batch = BatchSimulation(scenario, replicas=3)
    batch.advance(150)
    for replica in range(3):
        reference = ReferenceWorld(scenario, replica)
        for _ in range(150):
            reference.step()
        assert batch.agent_states(replica) == reference.agents
        assert batch.target_states(replica) == reference.targets


def test_equivalence_is_not_vacuous() -> None:
    """The compared runs do track targets, share information and move (so the checks above bite)."""
    scenario = load_scenario("evasive", {"agents": 20, "k": 5, "arena": 8.0, "steps": 200, "seed": 1})
    batch = BatchSimulation(scenario, replicas=1)
    start = batch.agent_states(0)
    batch.advance(200)
    assert batch.win_covered.sum() > 0 and batch.win_tracking.sum() > 0
    assert all(a.x != b.x for a, b in zip(start, batch.agent_states(0), strict=True))
