"""bob_bringup's launch files with the real `ros2 launch` (Jazzy, launch_ros) after a colcon build."""

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import batch_result, run_fleet
from ros2cli import Daemon, cli_env, command, poll, ros2, stop_launch

from bob_sim.ros.fleet.domain import DomainLease

OPTIONS = {"agents": "5", "k": "2", "steps": "150", "seed": "4", "arena": "8", "targets": "2"}


@pytest.fixture(scope="module")
def leases():
    held: list[DomainLease] = []
    yield held
    for lease in held:
        lease.release()


@pytest.fixture
def domain(leases: list[DomainLease]) -> int:
    """A domain no earlier test of this module used (each lease is held to the module's end), so nothing
    an earlier launch left behind can meet the next one."""
    leases.append(DomainLease())
    return leases[-1].domain_id


def test_a_lockstep_fleet_launch_equals_bob_fleet(built_workspace: Path, domain: int, tmp_path: Path) -> None:
    """With transport:=profile each launched process has its own Fast DDS profile, as bob-fleet's."""
    launched = tmp_path / "launched"
    arguments = [f"{name}:={value}" for name, value in OPTIONS.items()]
    arguments += [f"out:={launched}", "record_trajectory:=true", "transport:=profile"]
    done = subprocess.run(
        command(["launch", "bob_bringup", "fleet.launch.py", *arguments], built_workspace),
        env=cli_env(domain, tmp_path), capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    log = done.stdout + done.stderr
    finished = re.search(r"\[bob-metrics-\d+\]: process has finished cleanly", log)
    assert finished and finished.start() < log.index("sending signal 'SIGINT'"), log[-3000:]  # it ended the launch
    options = [item for name, value in OPTIONS.items() for item in (f"--{name}", value)]
    fleet = run_fleet(tmp_path / "fleet", *options, "--record-trajectory")
    ours = json.loads((launched / "metrics.json").read_text())
    assert ours["complete"] and ours["steps"] == 150
    assert (ours["xi"], ours["theta"]) == (fleet["xi"], fleet["theta"])
    assert 0 < ours["xi"] < 1  # the run tracked: the comparison bites
    trajectory = [np.load(d / "trajectory.npz")["positions"] for d in (launched, tmp_path / "fleet")]
    assert trajectory[0].shape == (150, 5 + 2, 2) and np.array_equal(*trajectory)
    world = json.loads((launched / "world.json").read_text())
    assert world["ok"] and world["dead_nodes"] == [] and world["mode"] == "lockstep"
    agents, targets = int(OPTIONS["agents"]), int(OPTIONS["targets"])
    names = {"world", "metrics", *(f"target_{m}" for m in range(targets)), *(f"bob_{i}" for i in range(agents))}
    profiles = {p.stem: p.read_text() for p in (launched / "dds").glob("*.xml")}
    ids = sorted(int(re.search(r"<participantID>(\d+)<", xml).group(1)) for xml in profiles.values())
    assert set(profiles) == names and ids == list(range(len(names))), (sorted(profiles), ids)


def test_buoy_launch_brings_the_lifecycle_agent_to_active_or_leaves_it(
    built_workspace: Path, domain: int, tmp_path: Path
) -> None:
    env = cli_env(domain, tmp_path)
    with Daemon(env):
        for autostart, namespace in (("true", "/bob_3"), ("false", "/fleet_a/bob_4")):
            log = tmp_path / f"launch-{autostart}.log"
            with log.open("w") as output:  # the child keeps its own copy of the file
                launch = subprocess.Popen(
                    command(["launch", "bob_bringup", "buoy.launch.py", f"namespace:={namespace}", "fleet_size:=5",
                             f"autostart:={autostart}"], built_workspace),
                    env=env, stdout=output, stderr=subprocess.STDOUT, start_new_session=True,
                )  # fmt: skip
            node = f"{namespace}/agent"
            try:
                if autostart == "true":
                    state = poll(["lifecycle", "get", node], env, lambda out: "active [3]" in out)
                    assert state.strip() == "active [3]", state
                    assert ros2(["param", "get", node, "fleet_size"], env).strip() == "Integer value is: 5"
                else:
                    state = poll(["lifecycle", "get", node], env, lambda out: "unconfigured" in out)
                    assert state.strip() == "unconfigured [1]", state
                    # unconfigured, a parameter can be set: the next configure reads it
                    assert "Set parameter successful" in ros2(["param", "set", node, "fleet_size", "6"], env)
                    assert "Transitioning successful" in ros2(["lifecycle", "set", node, "configure"], env)
                    assert ros2(["lifecycle", "get", node], env).strip() == "inactive [2]"
                    assert ros2(["param", "get", node, "fleet_size"], env).strip() == "Integer value is: 6"
            finally:
                stopped = stop_launch(launch)
            assert stopped, log.read_text()[-2000:]  # the agent ended on Ctrl-C by itself


def test_a_namespaced_fleet_launch_runs_under_its_namespace(built_workspace: Path, domain: int, tmp_path: Path) -> None:
    """namespace:=fleet_l: every topic of the launched fleet is under /fleet_l (seen by `ros2 topic list`
    while it runs), and the nodes find their parameters there: the run equals the batch simulator."""
    arguments = ["agents:=4", "k:=2", "arena:=8", "steps:=600", "seed:=3", f"out:={tmp_path / 'run'}"]
    env = cli_env(domain, tmp_path)
    want = {"/fleet_l/clock", "/fleet_l/swarm/agents", "/fleet_l/bob_0/pose", "/fleet_l/target_0/cmd_vel"}
    log = tmp_path / "launch.log"
    with Daemon(env), log.open("w") as output:
        launch = subprocess.Popen(
            command(["launch", "bob_bringup", "fleet.launch.py", *arguments, "namespace:=fleet_l"], built_workspace),
            env=env, stdout=output, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
        try:
            listed = set(poll(["topic", "list"], env, lambda out: want <= set(out.split()), timeout=60).split())
            launch.wait(timeout=300)  # it ends by itself with the run
        finally:
            stop_launch(launch)  # and whatever of it is left goes with its process group
    assert launch.returncode == 0, log.read_text()[-3000:]
    assert want <= listed, sorted(listed)
    assert {name for name in listed if not name.startswith("/fleet_l/")} <= {"/rosout", "/parameter_events"}, listed
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    reference = batch_result({"agents": 4, "k": 2, "arena": 8.0, "steps": 600, "seed": 3})
    assert metrics["complete"] and metrics["xi"] == reference.xi_per_replica()[0]
    assert metrics["theta"] == reference.theta_per_replica()[0]


BUOY_NODES = {"agent", "gps_bridge", "sensor_bridge", "drive_bridge", "gate"}


def test_buoy_launch_starts_a_whole_buoy_from_its_yaml_under_the_fleet_namespace(
    built_workspace: Path, domain: int, tmp_path: Path
) -> None:
    """The example buoy YAML with fleet_size 7: every node of the buoy in /fleet_b/bob_3, every topic and
    /diagnostics under /fleet_b; a fix published with `ros2 topic pub` comes out as the agent's pose in
    map metres; `ros2 service call` holds the buoy and its gate says so on /diagnostics."""
    env = cli_env(domain, tmp_path)
    log = tmp_path / "launch.log"
    ns = "/fleet_b/bob_3"
    with Daemon(env), log.open("w") as output:
        launch = subprocess.Popen(
            command(["launch", "bob_bringup", "buoy.launch.py", f"namespace:={ns}", "fleet_size:=7"], built_workspace),
            env=env, stdout=output, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
        try:
            state = poll(["lifecycle", "get", f"{ns}/agent"], env, lambda out: "active [3]" in out, timeout=60)
            assert state.strip() == "active [3]", state + log.read_text()[-2000:]
            nodes = set(poll(["node", "list"], env, lambda out: len(out.split()) >= 5).split())
            assert {n for n in nodes if not n.startswith("/launch_ros_")} == {f"{ns}/{name}" for name in BUOY_NODES}
            got = poll(["param", "get", f"{ns}/agent", "fleet_size"], env, lambda out: "value is" in out)
            assert got.strip() == "Integer value is: 7", got  # (a loaded machine may need the retries)
            got = poll(["param", "get", f"{ns}/gate", "geofence_margin_m"], env, lambda out: "value is" in out)
            assert got.strip() == "Double value is: 20.0", got
            fix = ("{header: {frame_id: gps}, status: {status: 0}, latitude: 59.9001, longitude: 10.7, "
                   "position_covariance_type: 1, position_covariance: [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]}")  # fmt: skip
            publisher = subprocess.Popen(
                command(["topic", "pub", "-r", "5", f"{ns}/fix", "sensor_msgs/msg/NavSatFix", fix]),
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
            )  # fmt: skip
            try:
                pose = ros2(["topic", "echo", "--once", f"{ns}/pose", "geometry_msgs/msg/PoseStamped"], env)
            finally:
                stop_launch(publisher)
            assert "frame_id: map" in pose and re.search(r"y: 11\.14\d+", pose), pose
            topics_listed = set(poll(["topic", "list"], env, lambda out: f"{ns}/cmd_vel_gated" in out).split())
            want = {f"{ns}/{t}" for t in ("fix", "imu", "contacts", "pose", "detections", "cmd_vel", "cmd_vel_gated",
                                          "drive_cmd", "inbox", "beacon")} | {"/fleet_b/diagnostics"}  # fmt: skip
            assert want <= topics_listed, sorted(want - topics_listed)
            assert {t for t in topics_listed if not t.startswith("/fleet_b/")} <= {"/rosout", "/parameter_events"}
            answer = ros2(["service", "call", f"{ns}/gate/hold", "std_srvs/srv/SetBool", "{data: true}"], env)
            assert "success=True" in answer and "operator_hold" in answer, answer
            held = poll(["topic", "echo", "--once", "/fleet_b/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"],
                        env, lambda out: f"name: {ns}/gate" in out and "operator_hold: held" in out, timeout=30)
            assert "operator_hold: held by the operator" in held, held
        finally:
            stopped = stop_launch(launch)
    assert stopped, log.read_text()[-2000:]
    assert "operator command on /fleet_b/bob_3/gate/hold: operator hold engaged" in log.read_text()


def test_buoy_launch_refuses_a_bad_yaml_naming_the_field(built_workspace: Path, domain: int, tmp_path: Path) -> None:
    bad = tmp_path / "buoy.yaml"
    bow_tie = "[[59.9, 10.7], [59.91, 10.72], [59.91, 10.7], [59.9, 10.72]]"
    bad.write_text(f"buoy:\n  datum: [59.9, 10.7]\n  geofence: {bow_tie}\n")
    done = subprocess.run(
        command(["launch", "bob_bringup", "buoy.launch.py", f"config:={bad}"], built_workspace),
        env=cli_env(domain, tmp_path), capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode != 0
    assert "buoy.geofence=" in done.stderr + done.stdout and "a simple polygon" in done.stderr + done.stdout
    assert "process started" not in done.stdout + done.stderr  # nothing started
