"""One agent node over real DDS meets a buoy's drivers as they are: a BEST_EFFORT GPS and sensor driver
is accepted, the pose may come as nav_msgs/Odometry (robot_localization), and the inputs' QoS can be set
from a params file (rclpy's QoS overrides)."""

import json
import subprocess
from pathlib import Path

import pytest
import yaml
from agent_driver import AGENT_PARAMS, SCRIPT, check_event_run, drive, leased_domain, ros_args, start, stop
from conftest import PY


@pytest.fixture
def domain():
    with leased_domain() as env:
        yield env


@pytest.mark.parametrize(("reliability", "pose_type"), [("best_effort", "pose_stamped"), ("reliable", "odometry")])
def test_the_agent_steps_on_a_sensor_drivers_inputs(domain, reliability: str, pose_type: str) -> None:
    """The agent's defaults match a BEST_EFFORT driver; with pose_type odometry it takes an Odometry pose.
    Either way it publishes exactly what the pure handling gives for the same positions."""
    params = {**AGENT_PARAMS, "pose_type": pose_type}
    agent = start([PY, "-m", "bob_agent.ros.node", *ros_args("/bob_0", params)], domain)
    report = drive(domain, "event", "--steps", "8", "--reliability", reliability, "--pose-type", pose_type,
                   agents=[agent])  # fmt: skip
    check_event_run(report, 8, AGENT_PARAMS)


def test_a_params_file_sets_the_qos_of_the_agents_inputs(domain, tmp_path: Path) -> None:
    """Overridden to RELIABLE, the pose subscription no longer matches a BEST_EFFORT driver; detections
    keep their BEST_EFFORT default (and match), the inbox its RELIABLE one."""
    params_file = tmp_path / "buoy.yaml"
    overrides = {"/bob_0/pose": {"subscription": {"reliability": "reliable", "depth": 5}}}
    params_file.write_text(yaml.safe_dump({"/bob_0/agent": {"ros__parameters": {"qos_overrides": overrides}}}))
    args = [*ros_args("/bob_0", AGENT_PARAMS), "--params-file", str(params_file)]
    agent = start([PY, "-m", "bob_agent.ros.node", *args], domain)
    try:
        done = subprocess.run([PY, str(SCRIPT), "qos", "--reliability", "best_effort"], env=domain,
                              capture_output=True, text=True, timeout=120)  # fmt: skip
    finally:
        log = stop(agent)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:] + log[-2000:]
    report = json.loads(done.stdout)
    assert report["reliability"] == {"pose": "RELIABLE", "detections": "BEST_EFFORT", "inbox": "RELIABLE"}
    assert report["matched"] == {"pose": 0, "detections": 1, "inbox": 1}


def test_a_bad_qos_override_stops_the_agent_naming_it(domain) -> None:
    override = "qos_overrides./bob_0/detections.subscription.reliability:=sometimes"
    done = subprocess.run([PY, "-m", "bob_agent.ros.node", *ros_args("/bob_0", AGENT_PARAMS), "-p", override],
                          env=domain, capture_output=True, text=True, timeout=60)  # fmt: skip
    assert done.returncode == 2, done.stderr[-2000:]
    assert "parameter rejected: qos_overrides./bob_0/detections.subscription" in done.stderr
    assert "reliability" in done.stderr
