"""A sea that is not ideal (docs/model.md section 9): the radio's range, loss, delay and held beacons, and
noisy, missing sensors, at their edges; noise never moves a true position, coverage uses the truth."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bob_agent.buoy import Buoy
from bob_agent.params import AgentParams
from bob_interfaces.beacon import BeaconRow, Sighting
from bob_interfaces.randomness import normal_pair, run_key
from bob_interfaces.validation import ParameterError
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import load_scenario
from bob_sim.scenario.sea import RadioParams, SensingParams
from bob_sim.world.link import LinkLayer
from bob_sim.world.sensing import Sensors
from bob_sim.world.step import World

KEY = run_key(5)


def row(sender: int, step: int, x: float = 0.0, y: float = 0.0, sighting: Sighting | None = None) -> BeaconRow:
    return BeaconRow(sender, step, x, y, sighting, False)


def heard(link: LinkLayer, positions: list[tuple[float, float]], step: int = 1) -> dict[int, list[int]]:
    beacons = {j: row(j, step, *p) for j, p in enumerate(positions)}
    got = link.deliver(step, beacons, list(range(len(positions))), positions)
    return {i: sorted(r.sender for r in rows) for i, rows in got.items()}


# ---- radio ----


def test_a_beacon_exactly_at_the_range_is_heard_and_one_just_beyond_is_not() -> None:
    link = LinkLayer(3, KEY, RadioParams(range=5.0))
    got = heard(link, [(0.0, 0.0), (3.0, 4.0), (0.0, -math.nextafter(5.0, 6.0))])
    assert got == {0: [1], 1: [0], 2: []}


def test_an_agent_that_hears_nobody_has_no_neighbours_no_sharing_and_no_repulsion() -> None:
    buoy = Buoy(0, AgentParams(k=3), KEY, max_age=0)
    buoy.perceive(1, 1.0, 1.0, [])
    buoy.hear([])
    state = buoy.decide()
    assert (state.vx, state.vy) == (0.0, 0.0) and not state.tracking  # at rest, searching, nothing pushes it
    buoy.perceive(2, 1.0, 1.0, [(1.5, 1.0)])
    state = buoy.decide()
    assert state.tracking and state.attraction == Sighting(1.5, 1.0, 2)  # its own sighting still works


def test_loss_one_loses_every_beacon_and_loss_zero_none() -> None:
    positions = [(float(i), 0.0) for i in range(6)]
    assert all(v == [] for v in heard(LinkLayer(6, KEY, RadioParams(loss=1.0)), positions).values())
    assert heard(LinkLayer(6, KEY, RadioParams(loss=0.0, delay=1)), positions, step=1) != heard(
        LinkLayer(6, KEY, RadioParams()), positions
    )  # with a delay only some arrive at once
    assert all(len(v) == 5 for v in heard(LinkLayer(6, KEY, RadioParams()), positions).values())


@pytest.mark.parametrize("max_age", [0, 1, 3])
def test_a_held_beacon_is_used_while_at_most_max_age_old(max_age: int) -> None:
    buoy = Buoy(0, AgentParams(k=3, t_mem=50), KEY, max_age)
    buoy.hear([row(1, 10, 2.0, 0.0, Sighting(2.5, 0.0, 9))])
    ages = {}
    for step in range(10, 10 + max_age + 3):
        buoy.perceive(step, 0.0, 0.0, [])
        ages[step - 10] = [r.sender for r in buoy.usable_beacons(step)]
    assert all(ages[a] == [1] for a in range(max_age + 1))
    assert all(ages[a] == [] for a in range(max_age + 1, max_age + 3))


def test_a_held_beacon_keeps_the_senders_position_and_sighting_as_sent_and_newest_wins() -> None:
    buoy = Buoy(0, AgentParams(k=3, t_mem=50), KEY, max_age=5)
    buoy.hear([row(1, 4, 1.0, 1.0, Sighting(3.0, 3.0, 4)), row(1, 2, 9.0, 9.0)])  # the older one arrives late
    buoy.perceive(6, 0.0, 0.0, [])
    assert buoy.usable_beacons(6) == [row(1, 4, 1.0, 1.0, Sighting(3.0, 3.0, 4))]


def test_radio_options_are_checked_and_a_sequential_order_refuses_a_real_radio() -> None:
    for bad in ({"range": -1.0}, {"loss": 1.5}, {"delay": -1}, {"max_age": 2.5}):
        with pytest.raises(ParameterError, match=r"^radio\."):
            RadioParams(**bad)
    with pytest.raises(ParameterError, match=r"engine\.update_order"):
        load_scenario("evasive", {"update_order": "sequential", "radio.loss": 0.1})


# ---- sensing ----


def test_pose_sigma_zero_is_the_truth_and_a_tiny_sigma_is_close_but_not_equal() -> None:
    truth = (1.25, -3.5)
    exact = Sensors(SensingParams(), KEY, 1.0)
    tiny = Sensors(SensingParams(pose_sigma=1e-9), KEY, 1.0)
    assert exact.pose(3, 7, truth) == truth
    noisy = tiny.pose(3, 7, truth)
    assert noisy != truth and math.dist(noisy, truth) < 1e-7


def test_p_detect_zero_never_detects_and_one_always_does() -> None:
    targets = [(0.5, 0.0), (0.0, 0.9), (5.0, 5.0)]
    never = Sensors(SensingParams(p_detect=0.0), KEY, 1.0)
    always = Sensors(SensingParams(p_detect=1.0), KEY, 1.0)
    assert all(never.detections(0, t, (0.0, 0.0), targets) == [] for t in range(1, 50))
    assert all(always.detections(0, t, (0.0, 0.0), targets) == targets[:2] for t in range(1, 50))


def test_p_detect_detects_about_its_share_independently_per_target() -> None:
    sensors = Sensors(SensingParams(p_detect=0.3), KEY, 1.0)
    seen = [sensors.detections(2, t, (0.0, 0.0), [(0.1, 0.0), (0.0, 0.1)]) for t in range(1, 2001)]
    first = sum((0.1, 0.0) in s for s in seen) / 2000
    both = sum(len(s) == 2 for s in seen) / 2000
    assert 0.26 < first < 0.34 and 0.06 < both < 0.12  # 0.3 and 0.09


def test_normal_pairs_have_unit_variance_and_no_correlation() -> None:
    from bob_interfaces.randomness import uniform

    pairs = [normal_pair(uniform(KEY, 1, t, 0), uniform(KEY, 1, t, 1)) for t in range(20_000)]
    xs, ys = [p[0] for p in pairs], [p[1] for p in pairs]
    mean = sum(xs) / len(xs)
    var = sum((x - mean) ** 2 for x in xs) / len(xs)
    corr = sum(x * y for x, y in pairs) / len(pairs)
    assert abs(mean) < 0.03 and abs(var - 1.0) < 0.04 and abs(corr) < 0.03 and all(map(math.isfinite, ys))


NOISY = {"pose_sigma": 0.5, "p_detect": 0.7, "detect_sigma": 0.3}


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), steps=st.integers(1, 30))
def test_noise_never_moves_a_true_position(seed: int, steps: int) -> None:
    scenario = load_scenario("evasive", {"agents": 12, "k": 4, "arena": 6.0, "seed": seed, **NOISY})
    world = World(scenario, run_key(seed))
    for t in range(1, steps + 1):
        before = (list(world.agents), list(world.targets))
        world.agent_inputs(t)
        assert (world.agents, world.targets) == before


def test_coverage_is_of_true_positions_even_when_the_agent_perceives_itself_elsewhere() -> None:
    scenario = load_scenario("evasive", {"agents": 3, "k": 1, "seed": 1, "sensing.pose_sigma": 5.0})
    world = World(scenario, run_key(1))
    world.agents[0] = world.targets[0]
    perceived = world.agent_inputs(1)[0].pose
    assert math.dist(perceived, world.targets[0]) > 1.0  # it believes itself out of range
    assert world.coverage() == [True]


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_every_step_of_a_noisy_run_counts_coverage_from_the_true_start_positions(seed: int) -> None:
    reference = ReferenceWorld(load_scenario("evasive", {"agents": 12, "k": 4, "arena": 5.0, "seed": seed, **NOISY}))
    for _ in range(60):
        agents, targets = list(reference.world.agents), list(reference.world.targets)
        expected = [any(math.dist(a, o) <= 1.0 for a in agents) for o in targets]
        assert reference.step().covered == expected
