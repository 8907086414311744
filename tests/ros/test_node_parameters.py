"""Nodes and the orchestrator reject bad parameters with a clear message naming them."""

import subprocess
import sys

import pytest
from conftest import PY, fleet_command


@pytest.mark.parametrize(
    ("module", "override", "named"),
    [
        ("bob_agent.ros.node", "k:=0", "k"),
        ("bob_agent.ros.node", "v_max:=-1.0", "v_max"),
        ("bob_agent.ros.node", "speed_rule:=fast", "speed_rule"),
        ("bob_agent.ros.node", "r_max:=1.0", "r_max"),
        ("bob_agent.ros.node", "pose_type:=gps", "pose_type='gps': one of pose_stamped, odometry"),
        ("bob_target.ros.node", "policy:=hide", "policy"),
        ("bob_target.ros.node", "arena:=-3.0", "arena"),
        ("bob_sim.ros.world_node.node", "mode:=bogus", "mode"),
        ("bob_metrics.ros.node", "targets:=0", "targets"),
    ],
)
def test_a_node_rejects_a_bad_parameter(module: str, override: str, named: str) -> None:
    extra = ["-r", "__ns:=/bob_0"] if module == "bob_agent.ros.node" else []
    done = subprocess.run(
        [PY, "-m", module, "--ros-args", *extra, "-p", override], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 2
    assert "parameter rejected" in done.stderr and named in done.stderr


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["--rate", "0"], "--rate"),
        (["--agents", "10", "--k", "10"], "fleet.k=10"),
        (["--timeout", "nan"], "--timeout"),
        (["--domain-id", "500"], "--domain-id"),
        (["--set", "bogus=1"], "bogus"),
        (["--link-loss", "1.5"], "radio.loss=1.5: a finite number in [0.0, 1.0]"),
        (["--set", "engine.update_order=sequential"], "engine.update_order='sequential': synchronous in a fleet"),
        (["--replicas", "2"], "run.replicas=2: 1 in a fleet"),
    ],
)
def test_the_orchestrator_rejects_bad_options_before_starting_anything(tmp_path, args, named) -> None:
    out = tmp_path / "never"
    done = subprocess.run(fleet_command(*args, "--out", str(out)), capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0]
    assert not out.exists()


def test_the_agent_node_runs_alone_and_takes_its_id_from_the_namespace() -> None:
    code = (
        "import rclpy; from bob_interfaces.ros import spinning; from bob_agent.ros.node import AgentNode;"
        "spinning.init(['x', '--ros-args', '-r', '__ns:=/fleet_a/bob_7']); n = AgentNode();"
        "print(n.buoy_id, n.params.k);"
        "n.destroy_node(); rclpy.try_shutdown()"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["7", "14"]
