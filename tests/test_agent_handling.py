"""The agent's input handling (bob_agent.core), without DDS: rejection per reason, the newest valid beacon
per sender with expiry by stamp, timer mode on the clock it is given, and properties over arbitrary inputs
(never raises, never a non-finite or over-speed command)."""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bob_agent.core import AgentCore, Command, ModeChange, Rules
from bob_agent.params import AgentParams
from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, Sighting, beacon_values, scaled_row
from bob_interfaces.steps import NS_PER_S, StepClock
from bob_interfaces.validation import ParameterError

CLOCK = StepClock(1.0)
Pose = tuple[int, str, float, float]
Detections = tuple[int, str, list[tuple[float, float]]]


def pose(x: float, y: float, step: int, frame: str = topics.FRAME) -> Pose:
    """A pose input as the node hands it to the core: (stamp ns, frame, x, y)."""
    return CLOCK.ns(step), frame, x, y


def detections(points: list[tuple[float, float]], step: int) -> Detections:
    return CLOCK.ns(step), topics.FRAME, points


def inbox(*rows: BeaconRow) -> list[float]:
    return [v for r in rows for v in beacon_values(r)]


def row(sender: int, step: int, x: float = 1.0, y: float = 1.0, sighting=None) -> BeaconRow:
    return BeaconRow(sender, step, x, y, sighting, False)


def core(**rules) -> AgentCore:
    return AgentCore(AgentParams(k=4), Rules(**{"buoy_id": 0, "fleet_size": 4, "arena": 20.0, **rules}), seed=3)


def step(agent: AgentCore, t: int, x: float = 0.0, y: float = 0.0, rows=(), seen=()) -> list:
    """One event-mode step: pose and detections of step t, then an inbox; everything the agent emitted."""
    perceived = agent.on_pose(*pose(x, y, t)) + agent.on_detections(*detections(list(seen), t))
    return perceived + agent.on_inbox(inbox(*rows))


def command(outputs: list) -> Command:
    (found,) = [o for o in outputs if isinstance(o, Command)]
    return found


def test_a_step_broadcasts_then_commands_with_the_fresh_beacons() -> None:
    agent = core()
    outputs = step(agent, 1, rows=[row(1, 1, 0.5, 0.0), row(2, 1, 0.0, 0.5)])
    beacon, cmd = outputs[0], command(outputs)
    assert beacon == BeaconRow(0, 1, 0.0, 0.0, None, False)
    assert cmd.step == 1 and cmd.vx < 0 and cmd.vy < 0  # pushed away from both neighbours
    assert agent.rejected == {}
    assert ModeChange(topics.SEARCH) in outputs


@pytest.mark.parametrize(
    ("bad", "reason"),
    [
        (row(7, 5), "beacon_unknown_sender"),
        (row(0, 5), "beacon_own_id"),
        (row(1, 6), "beacon_future"),
        (row(1, 1), "beacon_stale"),  # 4 steps old, beacon_max_age 3
        (row(1, 5, 30.0, 0.0), "beacon_outside_arena"),
        (row(1, 5, sighting=(0.0, 11.0, 4)), "beacon_outside_arena"),
        (row(1, 5, sighting=(0.0, 1.0, 6)), "beacon_sighting_after_stamp"),
        (row(1, 5, math.nan, 0.0), "beacon_non_finite"),
    ],
)
def test_a_bad_beacon_row_is_counted_and_never_used(bad: BeaconRow, reason: str) -> None:
    good = row(2, 5, -0.5, 0.0)
    agents = [core(beacon_max_age=3) for _ in range(3)]
    for agent in agents:
        step(agent, 4, rows=[row(3, 4, 3.0, 3.0)])
        agent.on_pose(*pose(0.0, 0.0, 5))
        agent.on_detections(*detections([], 5))
    with_bad, without, with_row_valid = agents
    got = command(with_bad.on_inbox(inbox(good, bad)))
    assert with_bad.rejected == {reason: 1}
    assert got == command(without.on_inbox(inbox(good)))
    # the same sender with a valid row at the same place would have changed the command
    valid = row(1, 5, bad.x if math.isfinite(bad.x) and abs(bad.x) < 10 else 0.3, 0.2)
    assert command(with_row_valid.on_inbox(inbox(good, valid))) != got


@pytest.mark.parametrize(
    ("message", "reason"),
    [
        (pose(0.0, 0.0, 2, frame="odom"), "pose_wrong_frame"),
        (pose(0.0, 0.0, 2, frame=""), "pose_wrong_frame"),
        (pose(math.inf, 0.0, 2), "pose_non_finite"),
        (pose(10.5, 0.0, 2), "pose_outside_arena"),
        (pose(0.0, 0.0, 1), "pose_stale"),
        (detections([(0.0, -10.5)], 2), "detections_outside_arena"),
        (detections([(math.nan, 0.0)], 2), "detections_non_finite"),
    ],
)
def test_a_bad_pose_or_detection_is_counted_and_does_not_step(message, reason: str) -> None:
    agent = core()
    step(agent, 1)
    is_pose = len(message) == 4
    handle = agent.on_pose if is_pose else agent.on_detections
    partner = detections([], 2) if is_pose else pose(0.0, 0.0, 2)
    other = agent.on_detections if is_pose else agent.on_pose
    assert handle(*message) + other(*partner) == []
    assert agent.rejected == {reason: 1} and agent.perceived == 1


def test_a_pose_that_overflows_through_the_unit_scale_is_non_finite() -> None:
    agent = AgentCore(AgentParams(), Rules(buoy_id=0, metres_per_unit=1e-9), seed=0)
    assert agent.on_pose(*pose(1e300, 0.0, 1)) == []
    assert agent.rejected == {"pose_non_finite": 1}


def scaled_run(metres: float) -> list:
    """Five steps of one agent whose every topic is in metres (metres per model unit `metres`): pose,
    detections and inbox rows are the same model positions times `metres`."""
    agent = core(metres_per_unit=metres)
    outputs = []
    for t in range(1, 6):
        rows = [row(1, t, 0.5 - 0.1 * t, 0.3), row(2, t - 1, -0.4, 0.2 * t, Sighting(1.5, -1.0, t - 1))]
        rows = [scaled_row(r, lambda v: v * metres) for r in rows]
        seen = [(1.2 * metres, -0.8 * metres)] if t % 2 else []
        outputs += step(agent, t, 0.1 * t * metres, -0.2 * metres, rows=rows, seen=seen)
    assert agent.rejected == {}
    return outputs


@pytest.mark.parametrize("metres", [2.0, 0.25])  # powers of two: every conversion is exact
def test_beacon_inbox_pose_and_cmd_vel_are_metres_through_one_scale(metres: float) -> None:
    """The strategy sees model units whatever the scale: a buoy on metres topics emits exactly the
    model-unit buoy's beacons (positions and sightings times metres_per_unit) and commands."""
    model, deployed = scaled_run(1.0), scaled_run(metres)
    assert len(model) == len(deployed) and any(isinstance(o, BeaconRow) and o.sighting for o in model)
    for unit, metric in zip(model, deployed, strict=True):
        if isinstance(unit, BeaconRow):
            assert metric == scaled_row(unit, lambda v: v * metres)
        elif isinstance(unit, Command):
            assert (metric.step, metric.vx, metric.vy) == (unit.step, unit.vx * metres, unit.vy * metres)
        else:
            assert metric == unit


def test_the_newest_row_per_sender_is_kept_and_expires_by_its_stamp() -> None:
    agent = core(beacon_max_age=2)
    step(agent, 1, rows=[row(1, 1, 0.5, 0.0)])
    step(agent, 2, rows=[row(1, 2, 0.0, 0.5), row(2, 2, 1.0, 1.0)])
    step(agent, 3, rows=[row(1, 1, 0.5, 0.0)])  # a delayed older row of sender 1 does not replace its newer one
    assert agent.heard[1].step == 2 and agent.heard[2].step == 2
    step(agent, 4)
    assert set(agent.heard) == {1, 2}  # 2 steps old: still usable
    step(agent, 5)
    assert agent.heard == {}  # 3 steps old: forgotten
    assert agent.rejected == {}


def test_a_later_inbox_of_the_same_step_decides_it_again_from_the_perceived_state() -> None:
    early, plain = core(), core()
    rows = [row(1, 2, 0.5, 0.0, sighting=(2.0, 2.0, 2)), row(2, 2, 0.0, 0.5)]
    for agent in (early, plain):
        step(agent, 1, rows=[row(1, 1, 0.4, 0.0)])
        agent.on_pose(*pose(0.1, 0.0, 2))
        agent.on_detections(*detections([], 2))
    first = command(early.on_inbox(inbox(row(9, 2))))  # an early, useless inbox (its row is rejected)
    again = early.on_inbox(inbox(*rows))
    assert command(again) == command(plain.on_inbox(inbox(*rows))) != first
    assert early.state == plain.state and ModeChange(topics.TRACK) in again
    assert command(step(early, 3)) == command(step(plain, 3))


def test_a_held_beacon_counts_as_a_neighbour_until_it_expires() -> None:
    def commands(max_age: int) -> list[Command]:
        agent = core(beacon_max_age=max_age)
        out = [command(step(agent, 1, rows=[row(1, 1, 0.5, 0.0)]))]
        return out + [command(step(agent, t)) for t in (2, 3)]

    held, dropped = commands(5), commands(0)
    assert held[0] == dropped[0]
    assert held[1].vx < dropped[1].vx  # still pushed away from sender 1 at step 2
    assert held[2].vx < dropped[2].vx


def test_a_stale_sighting_in_a_held_beacon_is_not_shared() -> None:
    agent = AgentCore(AgentParams(k=4, t_mem=2), Rules(buoy_id=0, beacon_max_age=10), seed=1)
    step(agent, 5, rows=[row(1, 5, 1.0, 0.0, sighting=(3.0, 3.0, 5))])
    assert agent.state.tracking
    step(agent, 6)
    assert agent.state.tracking  # the held sighting is 1 step old
    step(agent, 8)
    assert not agent.state.tracking  # 3 steps old > t_mem: its sender would have forgotten it


def test_an_overflowing_command_is_replaced_by_holding_still() -> None:
    agent = AgentCore(AgentParams(), Rules(buoy_id=0), seed=2)
    outputs = step(agent, 1, x=1.7e308, seen=[(-1.7e308, 0.0)])  # attraction across the whole float range
    assert command(outputs) == Command(1, 0.0, 0.0)
    assert agent.rejected == {"command_non_finite": 1} and (agent.state.vx, agent.state.vy) == (0.0, 0.0)


def test_inputs_before_the_first_step_and_malformed_inboxes_are_counted() -> None:
    agent = core()
    assert agent.on_inbox(inbox(row(1, 0))) == []
    assert agent.on_inbox([1.0, 2.0]) == []
    assert agent.rejected == {"inbox_before_first_step": 1, "inbox_bad_shape": 1}


def test_a_flood_of_future_stamps_is_bounded() -> None:
    agent = core()
    for t in range(1, 100):
        agent.on_detections(*detections([], 1000 + t))
    assert len(agent.pending) == 16 and agent.rejected == {"detections_backlog": 99 - 16}


def test_the_buoy_must_belong_to_its_fleet() -> None:
    with pytest.raises(ParameterError, match="buoy_id=4: an index below fleet_size=4"):
        Rules(buoy_id=4, fleet_size=4)


def test_timer_mode_steps_on_the_clock_it_is_given_only() -> None:
    agent = AgentCore(AgentParams(), Rules(buoy_id=0, timed=True, seconds_per_step=0.5), seed=0)
    assert agent.tick(10**9) == []  # no pose yet
    agent.on_pose(NS_PER_S + 123, topics.FRAME, 1.0, 2.0, NS_PER_S + 200)  # stamps need not be on a step
    first = agent.tick(1_700_000_000)  # 1.7 s: step 3
    assert [o.step for o in first if isinstance(o, BeaconRow | Command)] == [3, 3]
    assert agent.tick(1_900_000_000) == []  # still step 3
    agent.on_pose(4_900_000_000, topics.FRAME, 1.0, 2.0, 4_950_000_000)
    later = agent.tick(5_000_000_000)
    assert command(later).step == 10
    agent.on_pose(9 * NS_PER_S, topics.FRAME, 1.0, 2.0, 5 * NS_PER_S + 1)  # after the clock when it arrives
    assert agent.rejected == {"pose_future": 1}


# ---- properties over arbitrary inputs ----

FLOATS = st.one_of(
    st.floats(-12.0, 12.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1e308, 5e-324]),
)
STEPS = st.one_of(st.integers(0, 40), st.integers(-(2**31), 2**31 - 1))


def stamp_of(seconds: int, nanos: int | None) -> int:
    return seconds * NS_PER_S + (nanos or 0)


STAMPS = st.builds(stamp_of, STEPS, st.one_of(st.none(), st.integers(0, 999_999_999)))
FRAMES = st.sampled_from([topics.FRAME, topics.FRAME, topics.FRAME, "", "odom", "map "])


@st.composite
def pose_inputs(draw) -> Pose:
    return draw(STAMPS), draw(FRAMES), draw(FLOATS), draw(FLOATS)


@st.composite
def detection_inputs(draw) -> Detections:
    return draw(STAMPS), draw(FRAMES), draw(st.lists(st.tuples(FLOATS, FLOATS), max_size=4))


ROW_VALUES = st.lists(
    st.one_of(FLOATS, st.integers(-3, 50).map(float), st.sampled_from([1e18, 2.0**63, -1.0, 0.5])),
    min_size=9,
    max_size=9,
)


@st.composite
def inbox_inputs(draw) -> list[float]:
    rows = draw(st.lists(ROW_VALUES, max_size=6))
    data = [v for r in rows for v in r] + draw(st.lists(FLOATS, max_size=2))  # sometimes a ragged tail
    return data


@st.composite
def plausible_steps(draw) -> list[tuple[str, object]]:
    """A well-formed step with random values, so the strategy itself gets exercised."""
    t = draw(st.integers(1, 40))
    coordinate = st.one_of(*[st.floats(-12, 12)] * 6, st.sampled_from([1e154, -1e300, 1.7e308]))
    point = st.tuples(coordinate, coordinate)
    rows = [
        BeaconRow(draw(st.integers(0, 6)), draw(st.integers(max(0, t - 4), t)), *draw(point), None, False)
        for _ in range(draw(st.integers(0, 5)))
    ]
    seen = draw(st.lists(point, max_size=2))
    events = [("pose", pose(*draw(point), t)), ("detections", detections(seen, t)), ("inbox", inbox(*rows))]
    return [*events, ("tick", t * 10**9 + draw(st.integers(0, 10**9 - 1)))]


EVENTS = st.lists(
    st.one_of(
        st.tuples(st.just("pose"), pose_inputs()),
        st.tuples(st.just("detections"), detection_inputs()),
        st.tuples(st.just("inbox"), inbox_inputs()),
        st.tuples(st.just("tick"), st.integers(0, 2**62)),
        plausible_steps(),
        plausible_steps(),
        plausible_steps(),
    ),
    max_size=25,
)
PARAMS = st.builds(
    AgentParams,
    k=st.integers(1, 6),
    v_max=st.sampled_from([1e-9, 0.1, 3.0, 1e6]),
    omega=st.sampled_from([-2.0, 0.0, 1.0, 5.0]),
    c=st.sampled_from([0.0, 0.5, 1e9]),
    exponent=st.sampled_from([1.0, 6.0, 64.0]),
    eps=st.sampled_from([1e-300, 1e-9, 1.0]),
    speed_rule=st.sampled_from(["cap", "normalise"]),
)
RULES = st.builds(
    Rules,
    buoy_id=st.just(0),
    fleet_size=st.sampled_from([0, 3, 7]),
    arena=st.sampled_from([0.0, 20.0, 30.0]),
    beacon_max_age=st.integers(0, 6),
    metres_per_unit=st.sampled_from([1e-9, 1.0, 250.0]),
    seconds_per_step=st.sampled_from([0.1, 1.0, 60.0]),
    timed=st.booleans(),
)


def flatten(events) -> list[tuple[str, object]]:
    out = []
    for event in events:
        out.extend(event if isinstance(event, list) else [event])
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=PARAMS, rules=RULES, events=EVENTS, seed=st.integers(0, 2**63 - 1))
def test_arbitrary_inputs_never_raise_nor_yield_a_bad_command(params, rules, events, seed) -> None:
    agent = AgentCore(params, rules, seed)
    clock = [0]  # the ROS clock as the node gives it: the latest tick's

    def tick(ns: int) -> list:
        clock[0] = max(clock[0], ns)
        return agent.tick(ns)

    handlers = {
        "pose": lambda args: agent.on_pose(*args, clock[0]),
        "detections": lambda args: agent.on_detections(*args, clock[0]),
        "inbox": lambda data: agent.on_inbox(data, clock[0]), "tick": tick,
    }  # fmt: skip
    limit = params.v_max * rules.metres_per_unit / rules.seconds_per_step * (1 + 1e-12)
    for kind, given_input in flatten(events):
        for out in handlers[kind](given_input):
            if isinstance(out, Command):
                assert math.isfinite(out.vx) and math.isfinite(out.vy)
                assert math.hypot(out.vx, out.vy) <= limit
            elif isinstance(out, BeaconRow):
                values = [out.x, out.y, *(out.sighting or ())]
                assert all(math.isfinite(v) for v in values)
                assert agent.inside(out.x / rules.metres_per_unit, out.y / rules.metres_per_unit)  # rows in metres
    assert all(isinstance(count, int) and count > 0 for count in agent.rejected.values())
    assert all(r.sender != 0 and (not rules.fleet_size or r.sender < rules.fleet_size) for r in agent.heard.values())
