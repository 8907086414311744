"""The world's step order and kinematics (docs/model.md sections 3, 5, 6): wall clamp, coverage timing,
synchronous reads, the metrics Xi and Theta, and the counter-based random streams."""

import math
import statistics
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bob_agent.strategy import Sighting
from bob_interfaces.geometry import within
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_metrics.metrics import TrackingMetrics, theta, xi
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import load_scenario
from bob_sim.world.kinematics import agent_bound, moved
from bob_sim.world.sensing import contacts, detections


def world(agents: int = 2, **overrides) -> ReferenceWorld:
    """A small evasive world (L = 30, rho = 1, one target, k = 1) to be rearranged by hand."""
    return ReferenceWorld(load_scenario("evasive", {"agents": agents, "k": 1, "steps": 10, **overrides}))


def place(w: ReferenceWorld, i: int, x: float, y: float, **changes) -> None:
    w.set_agent(i, replace(w.agents[i], x=x, y=y, **changes))


def place_target(w: ReferenceWorld, x: float, y: float, heading: float = 0.0) -> None:
    w.set_target(0, replace(w.targets[0], x=x, y=y, heading=heading, encounters=0, escape_left=0, timer=0))


# --- Phase D: the agents' wall clamp ------------------------------------------------------------------


def test_agent_bound_is_half_arena_minus_margin() -> None:
    assert agent_bound(30.0, 0.5) == 14.5
    assert agent_bound(8.0, 0.5) == 3.5


def test_wall_clamp_keeps_the_stored_velocity() -> None:
    w = world()
    w.world.agents[0], w.world.agent_commands[0] = (14.45, -14.45), (0.1, -0.08)
    w.world.move_agents()
    assert w.world.agents[0] == (14.5, -14.5)
    assert w.world.agent_commands[0] == (0.1, -0.08)


def test_move_inside_the_arena_adds_the_velocity() -> None:
    assert moved((1.0, 2.0), (0.1, -0.05), 14.5) == pytest.approx((1.1, 1.95))


def test_agent_pushing_into_a_wall_keeps_its_velocity_as_inertia() -> None:
    w = world()
    place(w, 0, 14.45, 0.0, vx=0.1, vy=0.0)
    place(w, 1, -10.0, -10.0)
    place_target(w, -10.0, 10.0)
    for _ in range(2):
        w.step()
        assert w.agents[0].x == 14.5
        assert w.agents[0].vx == pytest.approx(0.1, abs=1e-6)


def test_headings_follow_each_last_move_and_hold_while_still() -> None:
    w = world(agents=3)
    assert w.world.agent_headings == [0.0] * 3 and w.world.target_headings == [0.0]
    w.world.agents = [(0.0, 0.0), (14.45, 3.0), (1.0, 1.0)]
    w.world.agent_commands = [(0.0, 0.1), (0.1, 0.1), (-0.1, 0.0)]
    w.world.move_agents()
    # the buoy at the wall turns along its clamped move, not its command
    assert w.world.agent_headings == pytest.approx([math.pi / 2, math.atan2(0.1, 0.05), math.pi])
    w.world.agent_commands = [(0.0, 0.0), (0.1, 0.0), (0.0, -0.1)]
    w.world.move_agents()
    assert w.world.agent_headings == pytest.approx([math.pi / 2, math.atan2(0.1, 0.05), -math.pi / 2])
    w.world.live[2] = False
    w.world.agent_commands[2] = (0.1, 0.0)
    w.world.move_agents()
    assert w.world.agent_headings[2] == pytest.approx(-math.pi / 2)  # a dead buoy stays, heading too
    w.world.targets, w.world.target_commands = [(0.0, 0.0)], [(-0.1, -0.1)]
    w.world.move_targets()
    assert w.world.target_headings == pytest.approx([-3 * math.pi / 4])


# --- Sensing -----------------------------------------------------------------------------------------


def test_sensing_is_inclusive_at_rho() -> None:
    assert within((0.0, 0.0), (1.0, 0.0), 1.0)
    assert not within((0.0, 0.0), (1.0, 1e-6), 1.0)
    assert contacts((0.0, 0.0), [(2.0, 0.0), (0.0, 1.0), (0.5, 0.5)], 1.0) == [1, 2]
    assert detections((0.0, 0.0), [(0.0, -1.0), (3.0, 0.0), (0.3, 0.0)], 1.0) == [(0.0, -1.0), (0.3, 0.0)]


# --- Phase A: coverage is taken before the targets move --------------------------------------------------


def test_target_covered_at_the_start_of_the_step_counts_even_if_it_flees_out_of_range() -> None:
    w = world()
    place(w, 0, 0.0, 0.0)
    place(w, 1, 10.0, 10.0)
    place_target(w, 0.9, 0.0)  # 0.9 <= rho from agent 0; the target flees along +x at 0.3 to 1.2
    record = w.step()
    assert record.covered == [True]
    assert w.targets[0].x == pytest.approx(1.2)
    assert record.tracking == [False, False]
    assert w.agents[0].tracking is False  # 1.2 > rho: the agent does not see the target's new position


def test_target_arriving_in_range_during_the_step_is_not_covered_yet_but_is_seen() -> None:
    w = world()
    place(w, 0, 0.0, 0.0)
    place(w, 1, 10.0, 10.0)
    place_target(w, 1.2, 0.0, heading=180.0)  # out of range; goes straight along -x at 0.3 to 0.9
    record = w.step()
    assert record.covered == [False]
    assert w.targets[0].x == pytest.approx(0.9)
    assert record.tracking == [False, False]  # Theta records the mode from before perception
    sighting = w.agents[0].sighting
    assert sighting is not None and sighting.time == 1
    assert (sighting.x, sighting.y) == pytest.approx((0.9, 0.0), abs=1e-12)
    assert w.agents[0].tracking is True
    assert w.agents[1].tracking is True  # agent 1's only neighbour is agent 0, which saw the target
    assert w.agents[1].attraction == sighting
    record = w.step()
    assert record.tracking == [True, True]
    assert record.covered == [True]  # agent 0 moved at most 0.1 toward it: now within rho at the start


# --- Phase C: synchronous reads ----------------------------------------------------------------------------


def three_agents(update_order: str) -> ReferenceWorld:
    """Agent 1 sees the target now; agent 0 holds an old own sighting; agent 2's only neighbour is agent 0.

    On the x axis: agent 1 at 0, agent 0 at 2, agent 2 at 4.5. With k = 1, agent 0's neighbour is
    agent 1 (2 < 2.5) and agent 2's is agent 0 (2.5 < 4.5).
    """
    w = world(3, update_order=update_order)
    old = Sighting(2.0, 3.0, 0)
    place(w, 0, 2.0, 0.0, sighting=old, attraction=old, tracking=True)
    place(w, 1, 0.0, 0.0)
    place(w, 2, 4.5, 0.0)
    place_target(w, 0.0, 0.5)  # agent 1 is in contact: the target flees along +y to (0, 0.8)
    return w


def test_phase_c_reads_own_sightings_as_left_by_phase_b() -> None:
    w = three_agents("synchronous")
    w.step()
    a0, a1, a2 = w.agents
    # Agent 1 saw the target at t = 1 and keeps its own sighting (agent 0's is older).
    assert a1.sighting is not None and a1.sighting.time == 1
    assert (a1.sighting.x, a1.sighting.y) == pytest.approx((0.0, 0.8))
    assert a1.attraction == a1.sighting
    # Agent 0 drops its old sighting for agent 1's newer one.
    assert a0.sighting is None
    assert a0.attraction == a1.sighting
    assert a0.tracking is True
    # Agent 2 reads agent 0's own sighting as it stood after phase B, not after agent 0's decision.
    assert a2.attraction == Sighting(2.0, 3.0, 0)
    assert a2.sighting is None
    assert a2.tracking is True


def test_sequential_option_reads_earlier_agents_decisions() -> None:
    w = three_agents("sequential")
    w.step()
    # Agent 0 decided first and dropped its own sighting, so agent 2 sees none.
    assert w.agents[0].sighting is None
    assert w.agents[2].attraction is None
    assert w.agents[2].tracking is False


# --- Section 5: metrics -----------------------------------------------------------------------------------


def test_xi_and_theta_formulas() -> None:
    assert xi(3, 3, 2) == pytest.approx(0.5)
    assert theta(4, 3, 3) == pytest.approx(4 / 9)
    assert xi(0, 0, 1) == 0.0
    assert theta(0, 0, 5) == 0.0


def test_tracking_metrics_totals_and_windows() -> None:
    # J = 2, N = 3, three steps, windows of 2 steps.
    metrics = TrackingMetrics(targets=2, window=2)
    metrics.record([True, False], [True, False, False])
    metrics.record([True, True], [True, True, True])
    metrics.record([False, False], [False, False, False])
    assert metrics.xi == pytest.approx((1 + 2 + 0) / (3 * 2))
    assert metrics.theta == pytest.approx((1 + 3 + 0) / (3 * 3))
    series = metrics.series()
    assert series["step"] == [2, 3]
    assert series["xi"] == pytest.approx([3 / 4, 0.0])
    assert series["theta"] == pytest.approx([4 / 6, 0.0])


def test_tracking_metrics_windows_are_consecutive_and_full() -> None:
    metrics = TrackingMetrics(targets=1, window=3)
    pattern = [True, False, False, True, True, True, False]
    for c in pattern:
        metrics.record([c], [c, not c])
    series = metrics.series()
    assert series["step"] == [3, 6, 7]
    assert series["xi"] == pytest.approx([1 / 3, 1.0, 0.0])
    assert series["theta"] == pytest.approx([0.5, 0.5, 0.5])
    assert metrics.xi == pytest.approx(4 / 7)
    assert metrics.theta == pytest.approx(0.5)


def test_metrics_from_a_reference_run_match_the_step_records() -> None:
    w = world()
    place(w, 0, 0.0, 0.0)
    place(w, 1, 10.0, 10.0)
    place_target(w, 1.2, 0.0, heading=180.0)
    metrics = TrackingMetrics(targets=1, window=1)
    records = [w.step() for _ in range(2)]
    for record in records:
        metrics.record(record.covered, record.tracking)
    # Step 1: not covered, nobody tracking; step 2: covered, both tracking (see the coverage test above).
    assert metrics.xi == pytest.approx(0.5)
    assert metrics.theta == pytest.approx(0.5)
    assert metrics.series()["xi"] == pytest.approx([0.0, 1.0])


# --- Section 6: randomness --------------------------------------------------------------------------------


def test_uniform_is_in_unit_interval_and_roughly_uniform() -> None:
    key = run_key(7)
    stream = stream_id(StreamKind.AGENT, 3)
    values = [uniform(key, stream, t, d) for t in range(500) for d in range(4)]
    assert all(0.0 <= u < 1.0 for u in values)
    assert statistics.fmean(values) == pytest.approx(0.5, abs=0.03)
    assert sum(u < 0.25 for u in values) == pytest.approx(500, abs=80)
    assert len(set(values)) == len(values)


@given(st.integers(0, 2**63 - 1), st.integers(0, 2**40), st.integers(0, 10**7), st.integers(0, 100), st.integers(0, 5))
def test_uniform_is_always_in_unit_interval(seed: int, stream: int, t: int, draw: int, replica: int) -> None:
    assert 0.0 <= uniform(run_key(seed, replica), stream, t, draw) < 1.0


def test_uniform_is_deterministic() -> None:
    a = uniform(run_key(42, 1), stream_id(StreamKind.TARGET, 0), 17, 2)
    b = uniform(run_key(42, 1), stream_id(StreamKind.TARGET, 0), 17, 2)
    assert a == b


def test_streams_steps_draws_seeds_and_replicas_differ() -> None:
    key = run_key(42)
    base = uniform(key, stream_id(StreamKind.AGENT, 0), 5, 0)
    assert uniform(key, stream_id(StreamKind.AGENT, 1), 5, 0) != base
    assert uniform(key, stream_id(StreamKind.TARGET, 0), 5, 0) != base
    assert uniform(key, stream_id(StreamKind.AGENT, 0), 6, 0) != base
    assert uniform(key, stream_id(StreamKind.AGENT, 0), 5, 1) != base
    assert uniform(run_key(43), stream_id(StreamKind.AGENT, 0), 5, 0) != base
    assert uniform(run_key(42, 1), stream_id(StreamKind.AGENT, 0), 5, 0) != base


def test_stream_ids_are_distinct_across_kinds_and_indices() -> None:
    ids = {stream_id(kind, i) for kind in StreamKind for i in range(100)}
    assert len(ids) == len(StreamKind) * 100


def test_replica_keys_are_distinct() -> None:
    keys = {run_key(seed, replica) for seed in range(20) for replica in range(20)}
    assert len(keys) == 400


def test_a_run_is_reproducible_from_its_seed() -> None:
    def run(seed: int, replica: int = 0) -> list:
        scenario = load_scenario("evasive", {"agents": 4, "k": 2, "arena": 4.0, "steps": 20, "seed": seed})
        w = ReferenceWorld(scenario, replica)
        records = [w.step() for _ in range(20)]
        return [w.agents, w.targets, records]

    assert run(5) == run(5)
    assert run(5)[0] != run(6)[0]
    assert run(5)[0] != run(5, replica=1)[0]
