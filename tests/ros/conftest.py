"""Helpers for the tests that run real fleets: orchestrator runs, fleet files, batch references."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import load_scenario

PY = sys.executable
HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(items) -> None:
    for item in items:
        if HERE in Path(item.fspath).parents:
            item.add_marker(pytest.mark.ros)


def fleet_command(*args: str) -> list[str]:
    return [PY, "-m", "bob_sim.ros.fleet.cli", *args]


def logs_of(run_dir: Path) -> str:
    texts = []
    for log in sorted((run_dir / "logs").glob("*.log")) if (run_dir / "logs").is_dir() else []:
        texts.append(f"--- {log.name}\n{log.read_text()[-1500:]}")
    return "\n".join(texts[:6])


def run_fleet(run_dir: Path, *args: str, timeout: float = 300) -> dict:
    """Run bob-fleet to completion with --json; the parsed result."""
    done = subprocess.run(
        fleet_command(*args, "--out", str(run_dir), "--json"), capture_output=True, text=True, timeout=timeout
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:] + logs_of(run_dir)
    return json.loads(done.stdout)


def start_fleet(run_dir: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        fleet_command(*args, "--out", str(run_dir), "--json"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip


def wait_for_json(path: Path, timeout: float = 120) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            return json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            time.sleep(0.1)
    raise AssertionError(f"{path} did not appear within {timeout} s")


def kill_mid_run(fleet: subprocess.Popen, run_dir: Path, process: str, after: float, status: int) -> tuple[dict, dict]:
    """SIGKILL `process` of a started fleet `after` s past readiness; (fleet.json, the run's result) once it ends."""
    info = wait_for_json(run_dir / "fleet.json")
    time.sleep(after)
    os.kill(info["processes"][process]["pid"], signal.SIGKILL)
    out, err = fleet.communicate(timeout=300)
    assert fleet.returncode == status, out[-3000:] + err[-2000:]
    return info, json.loads(out)


def process_gone(pid: int) -> bool:
    """True when no process `pid` exists (or it is a zombie-free unrelated reuse, which /proc shows)."""
    try:
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return True
    return b"bob_" not in cmdline


def domain_env(domain_id: int) -> dict[str, str]:
    return {**os.environ, "ROS_DOMAIN_ID": str(domain_id), "FASTDDS_BUILTIN_TRANSPORTS": "SHM"}


def batch_result(overrides: dict) -> BatchSimulation:
    scenario = load_scenario("evasive", overrides)
    sim = BatchSimulation(scenario, replicas=1)
    sim.advance(scenario.run.steps)
    return sim


def run_fleet_as(fleet_class: type, argv: list[str], **kwargs) -> tuple[int, object]:
    """Run a FleetRun subclass in this process with bob-fleet's options; (status, run)."""
    from bob_sim.ros.fleet import cli, layout
    from bob_sim.ros.fleet.dds_profile import MAX_PARTICIPANTS
    from bob_sim.ros.fleet.domain import DomainLease

    scenario, options = cli.prepare(argv)
    lease = DomainLease()
    try:
        ids = lease.participant_ids(len(layout.plan(scenario, options)), MAX_PARTICIPANTS)
        fleet = fleet_class(scenario, options, lease.domain_id, ids, lease, **kwargs)
        return fleet.run(), fleet
    finally:
        lease.release()
