"""One agent node over real DDS against a scripted buoy: ROS time only (sim time far from wall time, and
a /clock that pauses then runs fast), rejection counts on `rejected`, and the lifecycle node."""

import json
import subprocess

import pytest
from agent_driver import AGENT_PARAMS, SCRIPT, check_event_run, drive, leased_domain, ros_args, start, stop
from conftest import PY

from bob_interfaces.steps import NS_PER_S


@pytest.fixture
def domain():
    with leased_domain() as env:
        yield env


@pytest.mark.parametrize("base", [1000, 2_100_000_000])  # sim time far behind, and far ahead of, wall time
def test_the_agent_acts_on_sim_time_far_from_wall_time(domain, base: int) -> None:
    agent = start([PY, "-m", "bob_agent.ros.node", *ros_args("/bob_0", AGENT_PARAMS)], domain)
    report = drive(domain, "event", "--base", str(base), "--steps", "12", agents=[agent])
    check_event_run(report, 12, AGENT_PARAMS)


def test_the_timer_mode_follows_a_clock_that_pauses_then_runs_fast(domain) -> None:
    base = 1000
    params = {**AGENT_PARAMS, "rate": 1.0}  # one step per second of sim time
    agent = start([PY, "-m", "bob_agent.ros.node", *ros_args("/bob_0", params)], domain)
    report = drive(domain, "timer", "--base", str(base), agents=[agent])
    commands, phases = report["commands"], report["phases"]
    steps = [c["ns"] // NS_PER_S for c in commands]
    assert all(c["ns"] % NS_PER_S == 0 and c["ns"] <= c["clock"] for c in commands)  # never ahead of /clock
    assert steps == sorted(set(steps)) and all(base <= s < base + 26 for s in steps)
    assert phases["pause"] == phases["slow"]  # 3 s of wall time without /clock: no step
    # 20 sim seconds in 1 s of wall time: a wall-clock timer at 1 Hz would have stepped about once
    assert phases["fast"] - phases["pause"] >= 10


def test_the_lifecycle_agent_holds_station_while_inactive(domain) -> None:
    good = start([PY, "-m", "bob_agent.ros.lifecycle", *ros_args("/bob_0", AGENT_PARAMS)], domain)
    bad = start([PY, "-m", "bob_agent.ros.lifecycle", *ros_args("/bob_5", {**AGENT_PARAMS, "fleet_size": 2})], domain)
    try:
        done = subprocess.run([PY, str(SCRIPT), "lifecycle"], env=domain, capture_output=True, text=True, timeout=240)
        good_exit = good.wait(timeout=30)  # shutdown ends the program
    finally:
        logs = stop(good) + stop(bad)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:] + logs[-3000:]
    assert good_exit == 0
    report = json.loads(done.stdout)
    assert report["states"] == {
        "start": "unconfigured", "configured": "inactive", "deactivated": "inactive", "cleaned_up": "unconfigured",
    }  # fmt: skip
    assert [entry["ok"] for entry in report["log"] if "transition" in entry] == [True] * 7 + [False]
    assert report["bad"] == {"configure_ok": False, "state": "unconfigured"}  # buoy 5 is not in a fleet of 2

    commands = [(c["ns"] // NS_PER_S, c["vx"], c["vy"]) for c in report["commands"]]
    assert [c[0] for c in commands[:5]] == [1, 2, 3, 4, 5] and any(c[1] or c[2] for c in commands[:5])
    assert commands[5][1:] == (0.0, 0.0)  # deactivation: one zero command ...
    window = next(entry for entry in report["log"] if "inactive_window_end" in entry)
    assert window["commands"] == 6
    assert not any(b[1] in (6, 7, 8) for b in report["beacons"])  # ... and nothing from the inputs while inactive
    assert commands[6][0] == 9 and commands[7][1:] == (0.0, 0.0) and len(commands) == 8
