"""A statistical sanity check of the model against the paper's memory finding."""

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import load_scenario


def mean_xi(t_mem: int) -> float:
    scenario = load_scenario("evasive", {"t_mem": t_mem, "seed": 11})
    sim = BatchSimulation(scenario, replicas=2)
    sim.advance(20_000)
    return sum(sim.xi_per_replica()) / 2


def test_no_memory_tracks_far_worse_than_a_little_memory() -> None:
    without, with_memory = mean_xi(0), mean_xi(10)
    assert with_memory > 0.15
    assert without < 0.4 * with_memory
