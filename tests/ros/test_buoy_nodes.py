"""bob_buoy's nodes: bad parameters exit 2 naming them; the bridges and the gate, wired as on a buoy,
turn a GPS fix, an IMU heading and body-frame contacts into the agent's inputs, and the agent's command
into a body-frame drive command, within the gate's rules."""

import math
import subprocess

import pytest
from buoy_bench import Bench
from conftest import PY, domain_env

from bob_buoy.geodesy import Datum
from bob_sim.ros.fleet.domain import DomainLease

DATUM = Datum(59.9, 10.7)
FENCE_M = [(-100.0, -100.0), (100.0, -100.0), (100.0, 100.0), (-100.0, 100.0)]


@pytest.mark.parametrize(
    ("module", "override", "named"),
    [
        ("gps_bridge", "datum_lat:=95.0", "datum_lat out of range Min: -89.0, Max: 89.0"),
        ("gps_bridge", "max_horizontal_std_m:=0.0", "max_horizontal_std_m"),
        ("gate_node", "datum_lon:=200.0", "datum_lon out of range"),
        ("gate_node", "geofence:=[59.9, 10.7, 59.91, 10.72, 59.91, 10.7, 59.9, 10.72]", "geofence=[[59.9, 10.7], "),
        ("gate_node", "geofence:=[59.9, 10.7, 59.91]", "geofence="),
        ("gate_node", "home:=[59.9]", "home=[59.9]: [lat, lon] in degrees"),
        ("drive_bridge", "max_speed:=-1.0", "max_speed"),
        ("sensor_bridge", "max_age_s:=0.0", "max_age_s"),
    ],
)
def test_a_bridge_rejects_a_bad_parameter_naming_it(module: str, override: str, named: str) -> None:
    done = subprocess.run([PY, "-m", f"bob_buoy.ros.{module}", "--ros-args", "-p", override],
                          capture_output=True, text=True, timeout=60)  # fmt: skip
    assert done.returncode == 2, done.stderr[-2000:]
    assert "parameter rejected" in done.stderr and named in done.stderr, done.stderr
    if "geofence=[[" in named:
        assert "a simple polygon" in done.stderr and "cross" in done.stderr


def bench_env(bench: Bench) -> dict[str, str]:
    return domain_env(bench.domain_id)


@pytest.fixture
def bench(tmp_path, monkeypatch):
    monkeypatch.setenv("FASTDDS_BUILTIN_TRANSPORTS", "SHM")
    lease = DomainLease()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(lease.domain_id))
    fence = [v for east, north in FENCE_M for v in DATUM.to_geodetic(east, north)]
    datum = {"datum_lat": DATUM.datum_lat, "datum_lon": DATUM.datum_lon}
    params = {
        "gps_bridge": {**datum, "max_horizontal_std_m": 5.0},
        "sensor_bridge": {"max_age_s": 0.5},
        "drive_bridge": {"max_speed": 1.5, "max_yaw_rate": 0.5, "turn_time_s": 1.0, "max_course_error": 3.0},
        "gate": {**datum, "geofence": fence, "pose_timeout_s": 1.0, "geofence_margin_m": 10.0, "rate": 5.0},
    }
    made = Bench(params, DATUM, tmp_path, lease.domain_id)
    try:
        yield made
    finally:
        made.close()
        lease.release()


def drive_cmd_is(bench: Bench, forward: float, yaw_rate: float, **kwargs) -> bool:
    def done() -> bool:
        got = bench.got["drive_cmd"]
        return bool(got) and math.isclose(got[-1].linear.x, forward, abs_tol=1e-9) and math.isclose(
            got[-1].angular.z, yaw_rate, abs_tol=1e-9)  # fmt: skip

    return bench.spin_until(done, **kwargs)


def test_fix_heading_and_contacts_become_the_agents_inputs_and_its_command_a_drive_command(bench: Bench) -> None:
    north = math.pi / 2
    drivers = lambda: (bench.publish_fix(30.0, 40.0), bench.publish_heading(north))  # noqa: E731
    assert bench.spin_until(lambda: bench.got["pose"], every=drivers)
    pose = bench.got["pose"][-1]
    assert pose.header.frame_id == "map" and math.hypot(pose.pose.position.x - 30, pose.pose.position.y - 40) < 1e-6
    bench.spin(0.3, drivers)
    bench.publish_contacts([(10.0, 0.0), (0.0, -5.0)])  # 10 m ahead, 5 m to starboard
    assert bench.spin_until(lambda: bench.got["detections"], every=drivers)
    seen = [(p.position.x, p.position.y) for p in bench.got["detections"][-1].poses]
    assert seen == [pytest.approx((30.0, 50.0), abs=1e-6), pytest.approx((35.0, 40.0), abs=1e-6)]
    # the agent asks for 1 m/s east while the buoy faces north: forward 1 m/s, turning right at the limit
    assert drive_cmd_is(bench, 1.0, -0.5, every=lambda: (drivers(), bench.publish_command(1.0, 0.0)))
    assert bench.got["cmd_vel_gated"][-1].twist.linear.x == 1.0
    # contacts in the wrong frame, fixes without a fix: dropped and counted
    bench.publish_contacts([(1.0, 0.0)], frame="map")
    bench.publish_fix(0.0, 0.0, status=-1)
    assert bench.spin_until(lambda: (bench.status("sensor_bridge") or {}).get("values", {}).get(
        "rejected.contacts_wrong_frame") == "1", every=drivers, timeout=5)  # fmt: skip
    assert bench.spin_until(lambda: (bench.status("gps_bridge") or {}).get("values", {}).get(
        "rejected.no_fix") == "1", every=drivers, timeout=5)  # fmt: skip


def test_the_gate_holds_on_an_operator_hold_an_estop_and_a_lost_gps(bench: Bench) -> None:
    east = 0.0
    drivers = lambda: (bench.publish_fix(0.0, 0.0), bench.publish_heading(east), bench.publish_command(1.0, 0.0))  # noqa: E731
    assert drive_cmd_is(bench, 1.0, 0.0, every=drivers)
    for service in ("hold", "estop"):
        response = bench.call(service, True)
        assert response.success and "rule now: " + {"hold": "operator_hold", "estop": "emergency_stop"}[service] in (
            response.message)  # fmt: skip
        assert drive_cmd_is(bench, 0.0, 0.0, every=drivers)
        bench.spin(0.5, drivers)
        assert bench.got["drive_cmd"][-1].linear.x == 0.0  # it stays stopped while the agent still asks
        bench.call(service, False)
        assert drive_cmd_is(bench, 1.0, 0.0, every=drivers)
    # the GPS stops: within pose_timeout_s the gate holds, and says so
    still_agent = lambda: (bench.publish_heading(east), bench.publish_command(1.0, 0.0))  # noqa: E731
    assert drive_cmd_is(bench, 0.0, 0.0, every=still_agent, timeout=5)
    assert bench.spin_until(lambda: "GPS lost" in (bench.status("gate") or {}).get("message", ""), every=still_agent)
    assert bench.status("gate")["values"]["rule"] == "pose_stale"
    assert drive_cmd_is(bench, 1.0, 0.0, every=drivers)  # a fix again: the agent drives


def test_outside_the_geofence_the_gate_steers_back_and_return_keeps_station(bench: Bench) -> None:
    east = 0.0
    outside = lambda: (bench.publish_fix(130.0, 0.0), bench.publish_heading(east), bench.publish_command(1.0, 0.0))  # noqa: E731
    # 30 m east of the fence while the agent pushes east: the gate steers west (course pi: turn at the limit)
    assert bench.spin_until(lambda: bench.got["cmd_vel_gated"] and bench.got["cmd_vel_gated"][-1].twist.linear.x < 0,
                            every=outside)  # fmt: skip
    gated = bench.got["cmd_vel_gated"][-1].twist.linear
    assert (gated.x, gated.y) == pytest.approx((-1.0, 0.0))  # return_speed toward the border
    assert bench.spin_until(lambda: (bench.status("gate") or {}).get("values", {}).get("rule") == "geofence",
                            every=outside)  # fmt: skip
    # inside again, but the station: return keeps it at home (here: where it was when asked)
    inside = lambda: (bench.publish_fix(20.0, 0.0), bench.publish_heading(east), bench.publish_command(1.0, 0.0))  # noqa: E731
    assert bench.spin_until(lambda: bench.got["cmd_vel_gated"][-1].twist.linear.x == 1.0, every=inside)
    assert "returning to (20.00, " in bench.call("return", True).message
    drifted = lambda: (bench.publish_fix(25.0, -4.0), bench.publish_heading(east), bench.publish_command(1.0, 0.0))  # noqa: E731
    assert bench.spin_until(lambda: bench.got["cmd_vel_gated"][-1].twist.linear.x < 0, every=drifted)
    gated = bench.got["cmd_vel_gated"][-1].twist.linear
    assert gated.x < 0 < gated.y  # back toward the point, not the agent's east


def test_an_agent_in_timer_mode_follows_the_fix_and_a_dead_gps_holds_the_buoy(bench: Bench) -> None:
    """The real agent (timer mode, 2 steps a second) behind the GPS bridge and the gate: its beacon carries
    the newest fix, its commands pass the gate; with the GPS stopped the gate holds the buoy, the agent
    stops stepping and both say GPS lost; with no inbox at all the agent says it decides alone."""
    params = {"rate": 2.0, "seconds_per_step": 0.5, "fleet_size": 5, "pose_timeout_s": 1.5, "inbox_timeout_s": 1.0}
    args = [item for name, value in params.items() for item in ("-p", f"{name}:={value}")]
    command = [PY, "-m", "bob_agent.ros.node", "--ros-args", "-r", "__ns:=/bob_3", *args]
    agent = subprocess.Popen(command, env=bench_env(bench), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        east = [10.0]

        def drivers() -> None:
            east[0] += 0.05
            bench.publish_fix(east[0], 0.0)
            bench.publish_heading(0.0)

        got = bench.spin_until(lambda: len(bench.got["beacon"]) >= 6, every=drivers, timeout=30)
        if not got:
            agent.terminate()
            raise AssertionError(({k: len(v) for k, v in bench.got.items()}, agent.communicate(timeout=30)[0][-3000:]))
        fixes = [p.pose.position.x for p in bench.got["pose"]]
        for row in bench.got["beacon"][-4:]:
            assert row.data[2] in fixes  # the beacon's x is a fix's, bit for bit
        assert bench.got["beacon"][-1].data[2] > bench.got["beacon"][-4].data[2]  # and follows it east
        passed = lambda: any(g.header.stamp == c.header.stamp and g.twist == c.twist  # noqa: E731
                             for g in bench.got["cmd_vel_gated"] for c in bench.got["cmd_vel"][-3:])  # fmt: skip
        assert bench.spin_until(passed, every=drivers, timeout=10)  # the agent's commands pass the gate unchanged
        assert bench.spin_until(lambda: "deciding alone" in (bench.status("agent") or {}).get("message", ""),
                                every=drivers, timeout=10)  # fmt: skip
        heading_only = lambda: bench.publish_heading(0.0)  # noqa: E731 - the GPS is dead, the IMU is not
        commands = len(bench.got["cmd_vel"])
        assert drive_cmd_is(bench, 0.0, 0.0, every=heading_only, timeout=10)
        assert bench.spin_until(lambda: "GPS lost" in (bench.status("agent") or {}).get("message", ""),
                                every=heading_only, timeout=10)  # fmt: skip
        assert bench.status("agent")["level"] == b"\x02" and bench.status("agent")["values"]["gps"] == "lost"
        assert bench.status("gate")["values"]["rule"] == "pose_stale"
        stopped = len(bench.got["cmd_vel"])
        bench.spin(2.0, heading_only)
        assert len(bench.got["cmd_vel"]) == stopped > commands  # the agent no longer steps
        assert bench.got["drive_cmd"][-1].linear.x == 0.0
        assert bench.spin_until(lambda: len(bench.got["cmd_vel"]) > stopped, every=drivers, timeout=10)  # back
    finally:
        agent.terminate()
        log = agent.communicate(timeout=30)[0]
    assert "GPS lost: the newest pose is" in log and "GPS back: stepping again" in log, log[-2000:]
    assert "inbox silent: deciding alone" in log
