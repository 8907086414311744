"""The compiled batch engine equals the plain per-agent reference engine, step by step, bit for bit."""

import functools
import math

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
    "k_repulsion above k, split k": (
        "evasive",
        {"agents": 20, "fast": 5, "k": 4, "k_fast": 8, "arena": 8.0, "agent.k_repulsion": 10},
    ),
    "k_repulsion below k, sequential": (
        "evasive",
        {
            "agents": 20,
            "fast": 5,
            "k": 6,
            "k_fast": 3,
            "arena": 8.0,
            "agent.k_repulsion": 2,
            "update_order": "sequential",
        },
    ),
    "symmetric network, split k, J=2": (
        "evasive",
        {"agents": 20, "fast": 5, "k": 3, "k_fast": 8, "arena": 8.0, "agent.network": "symmetric", "targets.count": 2},
    ),
    "symmetric network with k_repulsion": (
        "evasive",
        {
            "agents": 20,
            "fast": 5,
            "k": 4,
            "k_fast": 8,
            "arena": 8.0,
            "agent.network": "symmetric",
            "agent.k_repulsion": 7,
        },
    ),
    "flee targets, J=3, non-integer exponent": (
        "evasive",
        {"agents": 15, "k": 4, "policy": "flee", "targets.count": 3, "arena": 6.0, "agent.exponent": 5.5},
    ),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("seed", [1, 2024])
def test_batch_equals_reference_step_by_step(name: str, seed: int) -> None:
    preset, overrides = CASES[name]
    assert_equal_step_by_step(load_scenario(preset, {**overrides, "seed": seed, "steps": 200}), 200)


def assert_equal_step_by_step(scenario, steps: int) -> int:
    """Step the reference and the batch engine side by side, comparing every agent and target each step;
    the agent-steps tracking (as recorded)."""
    reference = ReferenceWorld(scenario)
    batch = BatchSimulation(scenario, replicas=1)
    covered = tracking = 0
    for t in range(1, steps + 1):
        record = reference.step()
        covered += sum(record.covered)
        tracking += sum(record.tracking)
        batch.advance(1)
        assert batch.target_states(0) == reference.targets, f"targets differ at step {t}"
        assert batch.agent_states(0) == reference.agents, f"agents differ at step {t}"
    assert int(batch.win_covered.sum()) == covered
    assert int(batch.win_tracking.sum()) == tracking
    return tracking


@pytest.mark.parametrize("sea", [{}, {"sensing.pose_sigma": 0.3}, {"radio.range": 3.0}])
def test_every_replica_equals_its_reference_world(sea: dict) -> None:
    """In each of the batch engine's three steps: the ideal one, sensors alone, the beacon tables."""
    base = {"agents": 12, "fast": 3, "k": 4, "arena": 8.0, "steps": 150, "seed": 9}
    scenario = load_scenario("evasive", {**base, **sea})
    batch = BatchSimulation(scenario, replicas=3)
    batch.advance(150)
    for replica in range(3):
        reference = ReferenceWorld(scenario, replica)
        for _ in range(150):
            reference.step()
        assert batch.agent_states(replica) == reference.agents
        assert batch.target_states(replica) == reference.targets


@functools.cache
def events_of(name: str, seed: int) -> set[str]:
    """Which of the model's harder events happen in a compared run (the reference engine, as compared)."""
    preset, overrides = CASES[name]
    scenario = load_scenario(preset, {**overrides, "seed": seed, "steps": 200})
    reference = ReferenceWorld(scenario)
    half, found = scenario.world.arena / 2.0, set()
    tracking = [False] * scenario.agents
    for _ in range(200):
        reference.step()
        targets, agents = reference.targets, reference.agents
        if any(o.escape_left > 0 for o in targets):
            found.add("target escape")
        if any(abs(o.x) == half or abs(o.y) == half for o in targets):
            found.add("wall reflection")
        if any(a.attraction is not None and a.sighting is None for a in agents):
            found.add("attraction adopted from a neighbour")  # adopting drops the own sighting
        if any(was and not a.tracking for was, a in zip(tracking, agents, strict=True)):
            found.add("memory expiry")
        tracking = [a.tracking for a in agents]
        speeds = [math.hypot(a.vx, a.vy) for a in agents]
        v_max = [scenario.agent_params(i).v_max for i in range(scenario.agents)]
        if scenario.agent.speed_rule == "normalise" and all(
            s == pytest.approx(v) for s, v in zip(speeds, v_max, strict=True)
        ):
            found.add("renormalised speeds")  # every agent at exactly v_max, searching ones included
    return found


def test_equivalence_is_not_vacuous() -> None:
    """The compared runs contain target escapes, wall reflections, attractions adopted from a neighbour,
    memory expiry and (under speed_rule normalise) renormalised speeds, so the comparisons above bite."""
    every = set().union(*(events_of(name, 1) for name in CASES))
    assert every == {
        "target escape", "wall reflection", "attraction adopted from a neighbour", "memory expiry",
        "renormalised speeds",
    }  # fmt: skip
    assert "renormalised speeds" in events_of("sequential, normalise", 1)
    assert "renormalised speeds" not in events_of("J=3, small arena", 1)  # the cap rule lets agents go slower


SEA = {
    "radio range": ("evasive", {"agents": 20, "fast": 5, "k": 6, "arena": 8.0, "radio.range": 3.0}),
    "loss, delay, held beacons, J=2": (
        "evasive",
        {"agents": 16, "k": 5, "arena": 7.0, "targets.count": 2, "radio.loss": 0.3, "radio.delay": 2,
         "radio.max_age": 3},
    ),
    "loss alone, beacons of the step only": ("evasive", {"agents": 16, "k": 5, "arena": 7.0, "radio.loss": 0.3}),
    "loss with held beacons, no delay": (
        "evasive", {"agents": 16, "k": 5, "arena": 7.0, "radio.range": 3.0, "radio.loss": 0.3, "radio.max_age": 2}
    ),
    "delay longer than max_age": ("evasive", {"agents": 12, "k": 4, "arena": 6.0, "radio.delay": 3}),
    "noisy pose, missed and noisy detections, J=3": (
        "evasive",
        {"agents": 20, "k": 6, "arena": 8.0, "targets.count": 3, "sensing.pose_sigma": 0.4, "sensing.p_detect": 0.6,
         "sensing.detect_sigma": 0.2, "speed_rule": "normalise"},
    ),
    "noisy pose alone, mixed fleet, the paper's speed cap": (
        "evasive", {"agents": 20, "fast": 5, "k": 6, "arena": 8.0, "sensing.pose_sigma": 0.5}
    ),
    "missed detections alone, k_repulsion (beacon tables)": (
        "evasive", {"agents": 16, "k": 5, "arena": 7.0, "sensing.p_detect": 0.5, "agent.k_repulsion": 9}
    ),
    "adaptive k, J=3, targets counted in sight": (
        "evasive", {"agents": 24, "k": 6, "arena": 6.0, "targets.count": 3, "agent.adapt": "engagement"}
    ),
    "adaptive k, mixed fleet": (
        "evasive", {"agents": 20, "fast": 8, "k": 6, "arena": 8.0, "agent.adapt": "engagement"}
    ),
    "anchored adaptive k, J=3, a narrow band": (
        "evasive", {"agents": 24, "k": 6, "arena": 6.0, "targets.count": 3, "agent.adapt": "anchored",
                    "agent.adapt_k_ref": 5.0, "agent.adapt_band": 1.3}
    ),
    "anchored adaptive k, radio range, mixed fleet": (
        "evasive", {"agents": 20, "fast": 8, "k": 6, "arena": 8.0, "radio.range": 4.0, "agent.adapt": "anchored"}
    ),
    "k_repulsion with loss, delay and held beacons": (
        "evasive", {"agents": 16, "k": 5, "arena": 7.0, "radio.loss": 0.3, "radio.delay": 2, "radio.max_age": 3,
                    "agent.k_repulsion": 9}
    ),
    "k_repulsion with a radio range (fewer heard than k_repulsion), adaptive k": (
        "evasive", {"agents": 20, "fast": 5, "k": 4, "arena": 8.0, "radio.range": 3.0, "agent.k_repulsion": 12,
                    "agent.adapt": "engagement"}
    ),
    "everything at once": (
        "non-evasive",
        {"agents": 18, "arena": 7.0, "radio.range": 4.0, "radio.loss": 0.2, "radio.delay": 1, "radio.max_age": 2,
         "sensing.pose_sigma": 0.2, "sensing.p_detect": 0.8, "sensing.detect_sigma": 0.1, "agent.adapt": "engagement"},
    ),
}  # fmt: skip


def test_sensors_alone_take_the_ideal_neighbour_search_and_every_other_sea_the_beacon_tables() -> None:
    """Which compiled step each SEA case runs, so that the comparisons below cover both."""
    sensed = {name for name, (preset, overrides) in SEA.items()
              if BatchSimulation(load_scenario(preset, overrides), replicas=1).sensors_only}  # fmt: skip
    assert sensed == {
        "noisy pose, missed and noisy detections, J=3",
        "noisy pose alone, mixed fleet, the paper's speed cap",
    }


def test_the_sensors_alone_step_like_the_beacon_tables_at_the_fleet_size_of_the_experiments() -> None:
    overrides = {"agent.t_mem": 20, "sensing.pose_sigma": 0.5, "sensing.p_detect": 0.7, "seed": 4}
    scenario = load_scenario("evasive", overrides)  # 50 buoys, k = 14
    sensed, tables = (BatchSimulation(scenario, replicas=2, beacon_tables=b) for b in (False, True))
    assert sensed.sensors_only and not tables.sensors_only
    for sim in (sensed, tables):
        sim.advance(300)
    for replica in range(2):
        assert sensed.agent_states(replica) == tables.agent_states(replica)
        assert sensed.target_states(replica) == tables.target_states(replica)
    assert sensed.win_tracking.sum() == tables.win_tracking.sum() > 0


@pytest.mark.parametrize("name", list(SEA))
def test_batch_equals_reference_at_sea_step_by_step(name: str) -> None:
    """docs/model.md section 9 options in the compiled twin (bob_sim.engine.sea), bit for bit."""
    preset, overrides = SEA[name]
    tracking = assert_equal_step_by_step(load_scenario(preset, {**overrides, "seed": 3, "steps": 200}), 200)
    assert tracking > 0  # the run tracked: the comparison bites
