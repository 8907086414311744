"""Timer mode (an agent that steps on its ROS clock, as on a buoy): every stamp is judged against the clock
when it arrives; the newest fix at or before a step's perception time (the tick) is the one used; a dead
GPS stops the stepping and says so; a silent inbox leaves the agent deciding alone, and it says so."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from bob_agent.core import AgentCore, Command, Rules
from bob_agent.params import AgentParams
from bob_interfaces.beacon import BeaconRow

S = 1_000_000_000
SPEED = 0.7  # m/s east: where the buoy is at time t (s)


def timed_core(ns_per_step: int, **rules) -> AgentCore:
    return AgentCore(AgentParams(), Rules(buoy_id=0, fleet_size=3, seconds_per_step=ns_per_step / S, timed=True,
                                          **rules), seed=1)  # fmt: skip


def run(core: AgentCore, fixes: list[tuple[int, int]], ticks: list[int]) -> list[tuple[int, list]]:
    """Feed fixes (stamp, arrival, both ns) and ticks (ns) in time order; each tick with its outputs."""
    events = sorted([(arrival, 0, stamp) for stamp, arrival in fixes] + [(t, 1, t) for t in ticks])
    out = []
    for clock, kind, stamp in events:
        if kind == 0:
            core.on_pose(stamp, "map", SPEED * stamp / S, 2.0, clock_ns=clock)
        else:
            out.append((clock, core.tick(clock)))
    return out


@settings(max_examples=300, deadline=None)
@given(
    gps_hz=st.sampled_from([1, 2, 5]),
    seconds_per_step=st.floats(0.5, 2.0),
    timer_phase=st.floats(0.0, 0.999),
    gps_phase=st.floats(0.0, 0.999),
    latency_s=st.floats(0.0, 0.08),
)
def test_no_fresh_fix_is_rejected_and_the_beacon_follows_the_newest_fix(
    gps_hz, seconds_per_step, timer_phase, gps_phase, latency_s
) -> None:
    ns_per_step = round(seconds_per_step * S)
    period = S // gps_hz
    stamps = [round((k + gps_phase) * period) for k in range(40 * gps_hz)]
    fixes = [(stamp, stamp + round(latency_s * S)) for stamp in stamps]
    ticks = [round((j + timer_phase) * ns_per_step) for j in range(1, round(38 / seconds_per_step))]
    core = timed_core(ns_per_step)
    ticked = run(core, fixes, ticks)
    assert dict(core.rejected) == {}
    stepped = 0
    for clock, outputs in ticked:
        arrived = [stamp for stamp, arrival in fixes if arrival <= clock]
        if not arrived:
            assert outputs == []
            continue
        rows = [o for o in outputs if isinstance(o, BeaconRow)]
        assert len(rows) == 1 and rows[0].step == clock // ns_per_step
        assert math.isclose(rows[0].x, SPEED * max(arrived) / S, abs_tol=1e-9)  # the newest fix, not an older one
        assert any(isinstance(o, Command) and o.step == rows[0].step for o in outputs)
        stepped += 1
    assert stepped >= len(ticks) - 2


def test_a_fix_stamped_after_the_step_boundary_but_before_the_tick_is_used() -> None:
    """Steps of 2 s, a 1 Hz GPS, the timer late in its step (the case that lost 14 fixes before)."""
    core = timed_core(2 * S)
    fixes = [(k * S, k * S + S // 100) for k in range(1, 30)]
    ticks = [j * 2 * S + 19 * S // 10 for j in range(1, 14)]  # 1.9 s into each step
    ticked = run(core, fixes, ticks)
    assert dict(core.rejected) == {}
    beacons = [o.x for _, outs in ticked for o in outs if isinstance(o, BeaconRow)]
    assert beacons == [SPEED * ((2 * j + 1) * S) / S for j in range(1, 14)]  # the fix 1 s into the step, each step


def test_a_fix_stamped_after_the_clock_is_future_and_an_older_one_stale() -> None:
    core = timed_core(S)
    core.on_pose(5 * S, "map", 1.0, 1.0, clock_ns=4 * S)
    core.on_pose(3 * S, "map", 1.0, 1.0, clock_ns=4 * S)
    core.on_pose(2 * S, "map", 1.0, 1.0, clock_ns=4 * S)
    assert dict(core.rejected) == {"pose_future": 1, "pose_stale": 1}


def test_a_dead_gps_stops_the_stepping_and_the_agent_says_gps_lost() -> None:
    core = timed_core(S, pose_timeout_s=3.0)
    fixes = [(k * S, k * S) for k in range(1, 6)]  # the GPS dies after 5 s
    ticked = run(core, fixes, [j * S + S // 2 for j in range(1, 15)])
    stepped = [clock for clock, outs in ticked if outs]
    assert stepped == [j * S + S // 2 for j in range(1, 8)]  # up to 2.5 s after the last fix, then nothing
    assert core.gps_lost(14 * S) and not core.gps_lost(5 * S)
    assert core.pose_age_ns(14 * S) == 9 * S
    core.on_pose(15 * S, "map", 0.0, 0.0, clock_ns=15 * S)
    assert not core.gps_lost(15 * S) and core.tick(15 * S + 1)  # a fix again: it steps again


def test_a_silent_inbox_leaves_the_agent_deciding_alone_and_it_says_so() -> None:
    core = timed_core(S, inbox_timeout_s=2.0)
    core.on_pose(S, "map", 0.0, 0.0, clock_ns=S)
    assert core.tick(S + 1)
    assert core.alone(S + 1)  # nothing heard yet
    core.on_inbox([], clock_ns=S + 2)
    assert not core.alone(2 * S) and core.inbox_age_ns(2 * S) == S - 2
    core.on_pose(4 * S, "map", 0.0, 0.0, clock_ns=4 * S)
    outputs = core.tick(4 * S + 1)
    assert core.alone(4 * S + 1) and any(isinstance(o, Command) for o in outputs)  # it goes on alone
