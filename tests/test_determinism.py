"""Seeded runs are reproducible; seeds and replicas give independent streams (in the style of a seed test)."""

import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import load_scenario


def run(seed: int, replicas: int = 2, steps: int = 3000) -> BatchSimulation:
    scenario = load_scenario("evasive", {"agents": 20, "fast": 5, "k": 6, "arena": 12.0, "seed": seed})
    sim = BatchSimulation(scenario, replicas=replicas)
    sim.advance(steps)
    return sim


def test_two_copies_with_one_seed_agree_exactly() -> None:
    first, second = run(5), run(5)
    assert np.array_equal(first.agents, second.agents)
    assert np.array_equal(first.targets, second.targets)
    assert first.xi_per_replica() == second.xi_per_replica()


def test_different_seeds_and_replicas_differ() -> None:
    a, b = run(5), run(6)
    assert not np.array_equal(a.agents["x"], b.agents["x"])
    assert not np.array_equal(a.agents["x"][0], a.agents["x"][1])
    assert a.xi_per_replica()[0] != a.xi_per_replica()[1]


def test_chunked_advance_equals_one_call() -> None:
    whole = run(3, replicas=1, steps=2500)
    scenario = whole.scenario
    chunked = BatchSimulation(scenario, replicas=1)
    for part in (1, 999, 1000, 500):
        chunked.advance(part)
    assert np.array_equal(whole.agents, chunked.agents)
    assert np.array_equal(whole.win_covered, chunked.win_covered)
    assert whole.series() == chunked.series()


def test_hash_matches_splitmix64_reference_vector() -> None:
    """splitmix64 seeded with 0 first outputs 0xE220A8397B1DCDAF (the published reference output)."""
    from bob_interfaces.randomness import GOLDEN, mix64

    assert mix64(0 + GOLDEN) == 0xE220A8397B1DCDAF


def test_compiled_streams_equal_the_pure_streams() -> None:
    from bob_interfaces import randomness as pure
    from bob_sim.engine import jit_random as jit

    for seed, replica, index, step, draw in [(0, 0, 0, 0, 0), (7, 3, 12, 100, 1), (2**63 - 1, 99, 49, 400_000, 2)]:
        key = pure.run_key(seed, replica)
        jit_key = np.uint64(key)
        expected = pure.uniform(key, pure.stream_id(pure.StreamKind.AGENT, index), step, draw)
        assert jit.uniform(jit_key, jit.stream_id(jit.AGENT, index), step, draw) == expected
        expected = pure.uniform(key, pure.stream_id(pure.StreamKind.TARGET, index), step, draw)
        assert jit.uniform(jit_key, jit.stream_id(jit.TARGET, index), step, draw) == expected
