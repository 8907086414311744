"""Invariants under arbitrary configurations: agents stay in the arena, speeds never exceed v_max,
Xi and Theta stay in [0, 1]."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bob_agent.params import AgentParams
from bob_agent.strategy import AgentState, Sighting, decide, nearest_neighbours
from bob_interfaces.beacon import BeaconRow
from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import load_scenario

TOLERANCE = 1e-12  # v_max * v / |v| may round one ulp above v_max


@st.composite
def scenarios(draw):
    agents = draw(st.integers(2, 16))
    return load_scenario(
        "evasive",
        {
            "agents": agents,
            "fast": draw(st.integers(0, agents)),
            "k": draw(st.integers(1, agents - 1)),
            "k_fast": draw(st.integers(1, agents - 1)),
            "targets.count": draw(st.integers(1, 3)),
            "arena": draw(st.floats(1.5, 40.0)),
            "t_mem": draw(st.integers(0, 40)),
            "omega": draw(st.floats(0.0, 2.0)),
            "c": draw(st.floats(0.0, 2.0)),
            "policy": draw(st.sampled_from(["evasive", "waypoint", "flee"])),
            "speed_rule": draw(st.sampled_from(["cap", "normalise"])),
            "update_order": draw(st.sampled_from(["synchronous", "sequential"])),
            "counter": draw(st.sampled_from(["leaky", "strict"])),
            "seed": draw(st.integers(0, 2**32)),
            "window": draw(st.integers(1, 100)),
        },
    )


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios())
def test_batch_runs_respect_the_invariants(scenario) -> None:
    sim = BatchSimulation(scenario, replicas=2)
    bound = scenario.world.arena / 2 - scenario.world.wall_margin
    half = scenario.world.arena / 2
    v_max = sim.agent_vmax
    for _ in range(4):
        sim.advance(50)
        agents, targets = sim.agents, sim.targets
        assert np.all(np.abs(agents["x"]) <= bound) and np.all(np.abs(agents["y"]) <= bound)
        assert np.all(np.abs(targets["x"]) <= half) and np.all(np.abs(targets["y"]) <= half)
        speed = np.hypot(agents["vx"], agents["vy"])
        assert np.all(speed <= v_max * (1 + TOLERANCE))
        assert np.all(np.isfinite(agents["radius"]))
        target_speed = np.hypot(targets["vx"], targets["vy"])
        assert np.all(target_speed <= scenario.targets.speed * (1 + TOLERANCE))
    for values in (sim.xi_per_replica(), sim.theta_per_replica(), *sim.series()["xi"], *sim.series()["theta"]):
        assert all(0.0 <= v <= 1.0 for v in values)


coordinate = st.floats(-50.0, 50.0)
maybe_sighting = st.none() | st.builds(Sighting, coordinate, coordinate, st.integers(0, 100))


@settings(max_examples=200, deadline=None)
@given(
    state=st.builds(
        AgentState, coordinate, coordinate, st.floats(-1, 1), st.floats(-1, 1), st.booleans(),
        st.floats(0.5, 15.0), maybe_sighting, maybe_sighting,
    ),
    beacons=st.lists(
        st.builds(BeaconRow, st.integers(0, 99), st.just(0), coordinate, coordinate, maybe_sighting, st.booleans()),
        max_size=12,
    ),
    k=st.integers(1, 12),
    v_max=st.floats(0.01, 1.0),
    speed_rule=st.sampled_from(["cap", "normalise"]),
    r=st.floats(0.0, 0.999),
)  # fmt: skip
def test_a_decision_is_finite_and_within_v_max(state, beacons, k, v_max, speed_rule, r) -> None:
    params = AgentParams(k=k, v_max=v_max, speed_rule=speed_rule)
    decided = decide(state, nearest_neighbours(state, beacons, k), params, lambda: r)
    assert math.isfinite(decided.vx) and math.isfinite(decided.vy)
    assert math.hypot(decided.vx, decided.vy) <= v_max * (1 + TOLERANCE)
    assert decided.tracking == (decided.attraction is not None)
