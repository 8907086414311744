"""Driving one agent node against tests/ros/scripted_buoy.py, and replaying what it was sent into the
pure handling (bob_agent.core) to know what it should have published."""

import json
import os
import signal
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from conftest import PY

from bob_agent.core import AgentCore, Command, Rules
from bob_agent.params import AgentParams
from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.steps import NS_PER_S, StepClock
from bob_sim.ros.fleet.domain import DomainLease, fleet_environment

SCRIPT = Path(__file__).parent / "scripted_buoy.py"
AGENT_PARAMS = {"k": 2, "seed": 11, "fleet_size": 3, "arena": 10.0, "use_sim_time": True}


@contextmanager
def leased_domain() -> Iterator[dict[str, str]]:
    """The environment of a fresh, leased ROS domain (shared memory only, as a fleet's)."""
    lease = DomainLease()
    try:
        yield fleet_environment(lease.domain_id)
    finally:
        lease.release()


def ros_args(ns: str, params: dict) -> list[str]:
    args = ["--ros-args", "-r", f"__ns:={ns}"]
    for name, value in params.items():
        args += ["-p", f"{name}:={str(value).lower() if isinstance(value, bool) else value}"]
    return args


def start(command: list[str], env: dict[str, str]) -> subprocess.Popen:
    return subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip


def stop(process: subprocess.Popen) -> str:
    """Stop a started node (its process group) and return its stderr."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGTERM)
    try:
        return process.communicate(timeout=30)[1]
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        return process.communicate()[1]


def drive(env: dict[str, str], *args: str, agents: list[subprocess.Popen]) -> dict:
    """Run the scripted buoy against the started agent(s); its report."""
    try:
        done = subprocess.run([PY, str(SCRIPT), *args], env=env, capture_output=True, text=True, timeout=240)
    finally:
        logs = [stop(agent) for agent in agents if agent.poll() is None]
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:] + "\n".join(logs)[-3000:]
    return json.loads(done.stdout)


def replay(inputs: list[dict], params: dict, timed: bool = False) -> tuple[list[list[float]], list[Command]]:
    """What AgentCore emits for the same messages: the beacons (as published values) and commands."""
    strategy = {k: v for k, v in params.items() if k in AgentParams.__dataclass_fields__}
    rules = Rules(buoy_id=0, fleet_size=params["fleet_size"], arena=params["arena"], timed=timed)
    core = AgentCore(AgentParams(**strategy), rules, params["seed"])
    clock = StepClock(1.0)
    outputs = []
    for event in inputs:
        if event["kind"] == "pose":
            outputs += core.on_pose(clock.ns(event["step"]), topics.FRAME, event["x"], event["y"])
        elif event["kind"] == "detections":
            points = [tuple(p) for p in event["points"]]
            outputs += core.on_detections(clock.ns(event["step"]), topics.FRAME, points)
        else:
            outputs += core.on_inbox([v for row in event["rows"] for v in row])
    beacons = [beacon_values(o) for o in outputs if isinstance(o, BeaconRow)]
    return beacons, [o for o in outputs if isinstance(o, Command)]


def check_event_run(report: dict, steps: int, params: dict) -> None:
    """Beacons and commands equal the pure handling of the same inputs, bit for bit; counts published."""
    beacons, commands = replay(report["inputs"], params)
    assert [b for b in report["beacons"] if b[1] != 0] == beacons  # less the step-0 readiness hellos
    got = [(c["ns"], c["vx"], c["vy"]) for c in report["commands"] if c["ns"] != 0]  # and their commands
    assert got == [(c.step * NS_PER_S, c.vx, c.vy) for c in commands]
    assert len(commands) == steps and sum(c.vx != 0.0 for c in commands) > steps // 2
    assert report["rejected"] == {"beacon_unknown_sender": steps}
