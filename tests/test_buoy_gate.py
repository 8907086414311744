"""bob_buoy's plain cores of motion: the safety gate's rules, the drive's body command, the sensor's
contacts in map."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bob_buoy.drive import DriveRules, body_command
from bob_buoy.frames import map_to_body
from bob_buoy.gate import Gate, GateRules
from bob_buoy.geofence import Geofence
from bob_buoy.sensing import SensingRules, SensorCore

S = 1_000_000_000
FENCE = Geofence([(-50.0, -50.0), (50.0, -50.0), (50.0, 50.0), (-50.0, 50.0)])


def drive(gate: Gate, start: tuple[float, float], agent, seconds: float, drift=(0.0, 0.0), dt=0.5):
    """Move a buoy by the gate's commands plus a drift for `seconds` at `dt` steps; the positions and rules."""
    x, y = start
    seen = []
    for i in range(round(seconds / dt)):
        now = round(i * dt * S)
        gate.on_pose(now, x, y)
        command, _ = gate.command(now, now, agent(x, y))
        seen.append(((x, y), command.rule))
        x += (command.vx + drift[0]) * dt
        y += (command.vy + drift[1]) * dt
    return seen


def test_without_a_pose_or_with_an_old_one_the_gate_holds_and_says_gps_lost() -> None:
    gate = Gate(GateRules(pose_timeout_s=2.0))
    command, change = gate.command(0, 0, (1.0, 0.5))
    assert (command.vx, command.vy, command.rule) == (0.0, 0.0, "pose_stale") and change is None
    gate.on_pose(1 * S, 0.0, 0.0)
    command, change = gate.command(2 * S, 2 * S, (1.0, 0.5))
    assert (command.vx, command.vy, command.rule) == (1.0, 0.5, "agent")  # passed on unchanged
    assert (change.previous, change.rule) == ("pose_stale", "agent")
    command, change = gate.command(3 * S + 1, 3 * S + 1, (1.0, 0.5))
    assert command.rule == "pose_stale" and (command.vx, command.vy) == (0.0, 0.0) and "GPS lost" in change.why
    gate.on_pose(3 * S, 0.0, 0.0)  # a fresh fix releases it
    assert gate.command(3 * S + 1, 3 * S + 1, (1.0, 0.5))[0].rule == "agent"


def test_emergency_stop_beats_hold_beats_the_rest_and_both_last_until_released() -> None:
    gate = Gate(GateRules(), FENCE)
    gate.on_pose(0, 200.0, 0.0)  # outside the fence
    assert gate.command(0, 0, (1.0, 0.0))[0].rule == "geofence"
    gate.set_hold(True)
    assert gate.command(0, 0, (1.0, 0.0))[0].rule == "operator_hold"
    gate.set_estop(True)
    command, change = gate.command(0, 0, (1.0, 0.0))
    assert (command.rule, command.vx, command.vy) == ("emergency_stop", 0.0, 0.0)
    assert (change.previous, change.rule) == ("operator_hold", "emergency_stop")
    gate.set_hold(False)
    assert gate.command(0, 0, (1.0, 0.0))[0].rule == "emergency_stop"
    gate.set_estop(False)
    assert gate.command(0, 0, (1.0, 0.0))[0].rule == "geofence"
    gate.set_return(True)  # the fence beats a return
    assert gate.command(0, 0, (1.0, 0.0))[0].rule == "geofence"


@pytest.mark.parametrize("start", [(80.0, 10.0), (-70.0, -75.0), (0.0, 51.0), (60.0, 60.0)])
def test_outside_the_geofence_the_gate_steers_back_a_margin_inside_ignoring_the_agent(start) -> None:
    """The agent pushes east all the time: the gate brings the buoy back to margin inside, then lets the
    agent push it out again, so it never goes far outside and the agent's command never reaches the drive
    while the buoy is outside."""
    gate = Gate(GateRules(geofence_margin_m=5.0, return_speed=1.0), FENCE)
    seen = drive(gate, start, lambda x, y: (2.0, 0.0), 400.0)
    steps = len(seen)
    returned = next(i for i, (p, rule) in enumerate(seen) if rule == "agent")
    assert all(rule == "geofence" for _, rule in seen[:returned])
    assert FENCE.depth(seen[returned][0]) >= 5.0  # it came back a margin inside
    for (p, rule) in seen[returned:]:
        assert FENCE.depth(p) >= -1.0  # at most one step of the agent's 2 m/s x 0.5 s outside
        if FENCE.depth(p) < 0:
            assert rule == "geofence"
    assert steps > returned + 10 and {rule for _, rule in seen[returned:]} == {"agent", "geofence"}


@pytest.mark.parametrize("integral_gain,within", [(0.02, 0.05), (0.0, 1.0)])
def test_return_to_point_keeps_station_against_a_drift(integral_gain, within) -> None:
    """A 0.15 m/s current: the PI controller holds the point (to 5 cm), a P controller alone only nearby
    (its error is drift / gain = 0.75 m); a zero twist would drift 90 m in the 10 minutes."""
    gate = Gate(GateRules(station_gain=0.2, station_integral_gain=integral_gain, return_speed=1.0), FENCE)
    gate.on_pose(0, 20.0, 20.0)
    assert "returning to (20.00, 20.00)" in gate.set_return(True)  # no point given: where it is
    gate.set_return_point(-10.0, 5.0)
    seen = drive(gate, (20.0, 20.0), lambda x, y: (1.0, 1.0), 600.0, drift=(0.12, -0.09))
    assert {rule for _, rule in seen} == {"return_to_point"}
    (x, y), _ = seen[-1]
    error = math.hypot(x + 10.0, y - 5.0)
    assert error < within and (integral_gain or error > 0.5)
    assert "on station" in gate.why
    gate.set_return(False)
    assert gate.command(600 * S, 600 * S, (1.0, 1.0))[0].rule == "agent"


def test_return_goes_home_when_the_buoy_has_one() -> None:
    gate = Gate(GateRules(), FENCE, home=(3.0, 4.0))
    gate.on_pose(0, 0.0, 0.0)
    assert "(3.00, 4.00)" in gate.set_return(True)
    command, _ = gate.command(0, 0, None)
    assert command.rule == "return_to_point" and command.vx > 0 and command.vy > 0


def test_without_an_agent_command_only_an_override_is_sent() -> None:
    gate = Gate(GateRules())
    gate.on_pose(0, 0.0, 0.0)
    assert gate.command(0, 0, None)[0] is None
    gate.set_hold(True)
    assert gate.command(0, 0, None)[0].rule == "operator_hold"


@settings(max_examples=200, deadline=None)
@given(vx=st.floats(-5, 5), vy=st.floats(-5, 5), yaw=st.floats(-math.pi, math.pi))
def test_a_drive_that_turns_then_runs_moves_by_the_map_velocity(vx, vy, yaw) -> None:
    rules = DriveRules(max_speed=10.0, max_yaw_rate=10.0, turn_time_s=1.0)
    forward, yaw_rate = body_command(rules, vx, vy, yaw)
    heading = yaw + yaw_rate * 1.0
    assert forward * math.cos(heading) == pytest.approx(vx, abs=1e-12)
    assert forward * math.sin(heading) == pytest.approx(vy, abs=1e-12)


def test_the_drive_limits_speed_and_turn_and_turns_in_place_past_its_course_error() -> None:
    rules = DriveRules(max_speed=1.0, max_yaw_rate=0.3, turn_time_s=2.0, max_course_error=math.pi / 2)
    assert body_command(rules, 3.0, 0.0, 0.0) == (1.0, 0.0)
    assert body_command(rules, 0.0, 0.5, 0.0) == pytest.approx((0.5, 0.3))  # 90 degrees off: the limit
    assert body_command(rules, 0.0, 0.5, 1.2) == pytest.approx((0.5, (math.pi / 2 - 1.2) / 2.0))
    assert body_command(rules, -1.0, -0.1, 0.0)[0] == 0.0  # behind: turn first
    assert body_command(rules, 0.0, 0.0, 1.0) == (0.0, 0.0)


def test_contacts_wait_for_the_pose_and_heading_of_their_time_and_come_out_in_map() -> None:
    core = SensorCore(SensingRules(max_age_s=1.0))
    yaw, target = 0.7, (14.0, -3.0)
    body = map_to_body(10.0, 2.0, yaw, *target)
    assert core.on_contacts(5 * S, [body], 5 * S) == []  # the pose at 5 s is not known yet
    assert core.on_heading(5 * S, yaw, 5 * S) == []
    out = core.on_position(5 * S, 10.0, 2.0, 5 * S)
    assert [d.stamp_ns for d in out] == [5 * S] and out[0].points[0] == pytest.approx(target, abs=1e-12)
    # between two fixes: the position interpolated
    core.on_contacts(5 * S + S // 2, [(0.0, 0.0)], 5 * S)
    core.on_heading(6 * S, yaw, 6 * S)
    out = core.on_position(6 * S, 12.0, 2.0, 6 * S)
    assert out[0].points[0] == pytest.approx((11.0, 2.0))
    # no fix after it: the newest before it, once it waited max_age_s
    core.on_contacts(6 * S + 1, [(0.0, 0.0)], 6 * S)
    assert core.resolve(7 * S) == []
    assert core.resolve(7 * S + 1)[0].points[0] == (12.0, 2.0)
    # nothing within max_age_s before it: dropped and counted
    core.on_contacts(9 * S, [(1.0, 0.0)], 9 * S)
    assert core.resolve(10 * S) == [] and core.rejected == {"contacts_no_pose": 1}


def test_bad_contacts_are_dropped_by_reason() -> None:
    core = SensorCore(SensingRules(max_range_m=100.0))
    core.on_contacts(S, [(math.nan, 0.0)], S)
    core.on_contacts(S, [(200.0, 0.0)], S)
    core.on_contacts(2 * S, [(1.0, 0.0)], S)
    core.on_contacts(2 * S, [(1.0, 0.0)], S)
    assert core.rejected == {"contacts_non_finite": 1, "contacts_out_of_range": 1, "contacts_stale": 1}
