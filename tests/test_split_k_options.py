"""The split-k options (docs/SPLIT-K.md): agent.k_repulsion and agent.network = symmetric.

Their bit-equality between engines is in tests/test_batch_equivalence.py; here: what they mean, that "same as
k" is today's model, that they change a run, and that bad values are refused by name.
"""

import numpy as np
import pytest

from bob_agent import strategy
from bob_agent.params import AgentParams
from bob_interfaces.beacon import BeaconRow, Sighting
from bob_interfaces.validation import ParameterError
from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import load_scenario

SMALL = {"agents": 20, "fast": 5, "k": 4, "k_fast": 8, "arena": 8.0, "seed": 6, "steps": 400}


def beacon(sender: int, x: float) -> BeaconRow:
    return BeaconRow(sender, 1, x, 0.0, None, False)


def test_symmetric_network_adds_the_buoys_that_have_it_among_their_own_k_nearest() -> None:
    me = strategy.initial_state(0.0, 0.0, AgentParams(k=1))
    heard = [beacon(1, 3.0), beacon(2, -4.0), beacon(3, -9.0)]
    # k = 1 for all: 0's nearest is 1; 2's nearest is 0 (4 < 5 < 7); 3's nearest is 2.
    knn = AgentParams(k=1, network="symmetric", peer_k=1)
    assert [b.sender for b in strategy.symmetric_neighbours(me, 0, heard, 1, knn)] == [1, 2]
    # Buoy 3 is fast with k = 2: its two nearest are 2 (5) and 0 (9), so it is heard as well, farthest last.
    fast = AgentParams(k=1, network="symmetric", peer_k=1, peer_k_fast=2, peer_first_fast=3)
    assert [b.sender for b in strategy.symmetric_neighbours(me, 0, heard, 1, fast)] == [1, 2, 3]


def test_symmetric_network_breaks_distance_ties_by_lower_id() -> None:
    me = strategy.initial_state(0.0, 0.0, AgentParams(k=1))
    heard = [beacon(1, -0.5), beacon(2, 2.0), beacon(3, 1.0)]  # 3 has the buoy at 0 and buoy 2 at distance 1
    params = AgentParams(k=1, network="symmetric", peer_k=1)
    assert [b.sender for b in strategy.symmetric_neighbours(me, 0, heard, 1, params)] == [1, 3]  # 3 takes 0 over 2
    assert [b.sender for b in strategy.symmetric_neighbours(me, 9, heard, 1, params)] == [1]  # 3 takes 2 over 9


def test_a_symmetric_neighbour_shares_its_sighting() -> None:
    me = strategy.initial_state(0.0, 0.0, AgentParams(k=1))
    sighting = Sighting(-4.5, 0.0, 1)
    heard = [beacon(1, 3.0), BeaconRow(2, 1, -4.0, 0.0, sighting, True)]
    for network, tracking in (("knn", False), ("symmetric", True)):
        params = AgentParams(k=1, network=network, peer_k=1)
        k_i = strategy.nearest_neighbours(me, heard, 1)
        informers = strategy.symmetric_neighbours(me, 0, heard, 1, params) if network == "symmetric" else k_i
        state = strategy.decide(me, informers, params, lambda: 0.5, 1, k_i)
        assert state.tracking is tracking
        assert (state.attraction == sighting) is tracking


def test_repulsion_uses_k_repulsion_neighbours_and_strength() -> None:
    me = strategy.initial_state(0.0, 0.0, AgentParams(k=1))
    heard = [beacon(1, 1.0), BeaconRow(2, 1, 0.0, -1.5, None, False)]
    one = strategy.decide(me, heard[:1], AgentParams(k=1), lambda: 0.0, 1)
    both = strategy.decide(me, heard[:1], AgentParams(k=1, k_repulsion=2), lambda: 0.0, 1, heard)
    assert one.vx < 0.0 and one.vy == 0.0  # pushed away from 1 alone
    assert both.vx < 0.0 < both.vy  # and from 2, which is not a neighbour for sharing
    alone = strategy.decide(me, heard[:1], AgentParams(k=1, k_repulsion=1), lambda: 0.0, 1, heard[:1])
    assert alone == one  # k_repulsion = k is the default model


def run(**overrides: object) -> np.ndarray:
    sim = BatchSimulation(load_scenario("evasive", {**SMALL, **overrides}), replicas=1)
    sim.advance(SMALL["steps"])
    return sim.agents[0].copy()


def test_same_as_k_is_todays_model_and_each_option_changes_a_run() -> None:
    default = run()
    homogeneous = {"fast": 0, "k": 4, "k_fast": None}
    assert np.array_equal(run(**homogeneous), run(**homogeneous, **{"agent.k_repulsion": 4}))
    assert not np.array_equal(default, run(**{"agent.k_repulsion": 4}))  # the fast agents' 8 became 4
    assert not np.array_equal(default, run(**{"agent.network": "symmetric"}))


@pytest.mark.parametrize("k_repulsion", [1, 19])
def test_edge_values_of_k_repulsion_run(k_repulsion: int) -> None:
    agents = run(**{"agent.k_repulsion": k_repulsion})
    assert np.isfinite(agents["x"]).all() and np.isfinite(agents["vx"]).all()


@pytest.mark.parametrize(
    ("overrides", "name", "allowed"),
    [
        ({"agent.k_repulsion": 20}, "agent.k_repulsion=20", "[0, 19]"),
        ({"agent.network": "ring"}, "agent.network='ring'", "knn, symmetric"),
        ({"agent.network": "symmetric", "radio.loss": 0.1}, "agent.network='symmetric'", "knn with radio"),
        ({"agent.network": "symmetric", "update_order": "sequential"}, "agent.network='symmetric'", "sequential"),
        ({"agent.peer_k_fast": 3}, "agent.peer_k_fast=3", "fleet"),
    ],
)
def test_bad_values_are_refused_by_name(overrides: dict, name: str, allowed: str) -> None:
    with pytest.raises(ParameterError) as error:
        load_scenario("evasive", {**SMALL, **overrides})
    assert name in str(error.value) and allowed in str(error.value)
