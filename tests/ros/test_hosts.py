"""A rehearsal of buoys at sea (`bob-fleet --hosts netns`): hosts as network namespaces, UDP only.

Needs root (network namespaces) and iproute2's `ip`; CI runs as root. Each test is a small fleet.
"""

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import batch_result, process_gone, run_fleet, start_fleet, wait_for_json

from bob_sim.ros.fleet import netns

pytestmark = pytest.mark.skipif(
    os.geteuid() != 0 or shutil.which("ip") is None,
    reason="--hosts netns needs root and iproute2's `ip` (network namespaces)",
)

# 6 buoys, 2 per process: 3 buoy hosts and the shore.
SMALL = ["--agents", "6", "--agents-per-process", "2", "--k", "3", "--arena", "5", "--seed", "5"]


def run_namespaces(pid: int) -> list[str]:
    """The namespaces of the bob-fleet run whose orchestrator has `pid`."""
    return [n for n in netns.namespaces() if n.startswith(f"{netns.PREFIX}-{pid}-")]


def fast_dds_shm(pid: int) -> list[str]:
    """The Fast DDS shared-memory files (segments, ports, data sharing) process `pid` has mapped or open."""
    paths = [line.split()[-1] for line in Path(f"/proc/{pid}/maps").read_text().splitlines()]
    paths += [os.readlink(fd) for fd in Path(f"/proc/{pid}/fd").iterdir() if fd.is_symlink()]
    return [p for p in paths if p.startswith(("/dev/shm/fastrtps", "/dev/shm/fast_datasharing", "/dev/shm/sem.fast"))]


def test_a_lossy_lockstep_run_across_hosts_equals_the_shared_memory_run_bit_for_bit(tmp_path: Path) -> None:
    """The model's seeded link-layer loss is the lossy radio: the same seed, the same run on both."""
    args = [*SMALL, "--steps", "50", "--radio-loss", "0.3", "--record-trajectory"]
    across = run_fleet(tmp_path / "netns", *args, "--hosts", "netns")
    shared = run_fleet(tmp_path / "shm", *args)
    assert across["ok"] and across["hosts"] == "netns" and across["dead_nodes"] == []
    assert (across["xi"], across["theta"]) == (shared["xi"], shared["theta"])
    assert across["steps"] == shared["steps"] == 50
    positions = [np.load(tmp_path / run / "trajectory.npz")["positions"] for run in ("netns", "shm")]
    assert positions[0].shape == (50, 7, 2) and np.array_equal(positions[0], positions[1])
    perfect = batch_result({"agents": 6, "k": 3, "arena": 5.0, "seed": 5, "steps": 50})  # the loss acts
    assert (across["xi"], across["theta"]) != (perfect.xi_per_replica()[0], perfect.theta_per_replica()[0])
    info = wait_for_json(tmp_path / "netns" / "fleet.json")
    hosts = info["hosts"]
    assert sorted(hosts) == ["buoy1", "buoy2", "buoy3", "shore"]
    assert len({h["address"] for h in hosts.values()}) == 4
    assert {p["host"] for name, p in info["processes"].items() if p["buoys"]} == {"buoy1", "buoy2", "buoy3"}
    assert {p["host"] for name, p in info["processes"].items() if not p["buoys"]} == {"shore"}
    assert not any(h["namespace"] in netns.namespaces() for h in hosts.values())  # removed at the normal end


def test_a_buoy_hosts_link_down_loses_its_buoys_and_they_rejoin_when_it_is_back(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    # Realtime at 20 Hz for 300 steps: 15 s of run, whatever the machine's load.
    args = [*SMALL, "--steps", "300", "--mode", "realtime", "--rate", "20", "--timeout", "1.5", "--tolerate-lost"]
    fleet = start_fleet(run_dir, *args, "--hosts", "netns")
    info = wait_for_json(run_dir / "fleet.json")
    host = info["hosts"]["buoy2"]
    for process in info["processes"].values():  # UDP only: no process maps any shared memory
        assert fast_dds_shm(process["pid"]) == []
    time.sleep(2.0)
    down = ["ip", "-n", host["namespace"], "link", "set", host["interface"]]
    subprocess.run([*down, "down"], check=True)
    time.sleep(4.0)
    subprocess.run([*down, "up"], check=True)
    up_at = time.monotonic()
    out, err = fleet.communicate(timeout=120)
    assert fleet.returncode == 0, out[-3000:] + err[-2000:]
    result = json.loads(out)
    victims = [n for n, p in info["processes"].items() if p.get("host") == "buoy2"]
    assert victims == ["agents_2-3"]
    assert result["ok"] and result["steps"] == 300
    assert sorted(d["node"] for d in result["dead_nodes"]) == ["bob_2", "bob_3"]
    assert {d["cause"] for d in result["dead_nodes"]} == {"unheard"} and result["lost_nodes"]
    rejoined = {d["node"]: d for d in result["rejoined_nodes"]}
    assert sorted(rejoined) == ["bob_2", "bob_3"]
    for dead in result["dead_nodes"]:
        back = rejoined[dead["node"]]
        assert dead["step"] < back["step"] < 300 and back["monotonic_s"] > up_at


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_removes_the_hosts(tmp_path: Path, sig: signal.Signals) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, *SMALL, "--steps", "1000000", "--hosts", "netns")
    info = wait_for_json(run_dir / "fleet.json")
    assert len(run_namespaces(fleet.pid)) == 5  # shore, 3 buoy hosts, the radio
    fleet.send_signal(sig)
    fleet.communicate(timeout=60)
    assert fleet.returncode == 130
    assert run_namespaces(fleet.pid) == []
    assert all(process_gone(p["pid"]) for p in info["processes"].values())


def test_a_sigkilled_orchestrators_hosts_are_removed_by_the_next_run_and_only_those(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, *SMALL, "--steps", "1000000", "--hosts", "netns")
    info = wait_for_json(run_dir / "fleet.json")
    os.kill(fleet.pid, signal.SIGKILL)
    fleet.wait()
    left = run_namespaces(fleet.pid)
    assert len(left) == 5, "a SIGKILLed run left nothing to clean: the test would prove nothing"
    orphans = [p["pid"] for p in info["processes"].values()]
    assert not all(process_gone(pid) for pid in orphans)  # its nodes outlived it, inside its hosts
    foreign = f"bobtest-{os.getpid()}"  # another program's namespace, and a live run's
    live = netns.HostNetwork(1)
    subprocess.run(["ip", "netns", "add", foreign], check=True)
    try:
        live.create()
        result = run_fleet(tmp_path / "next", "--agents", "2", "--k", "1", "--arena", "8", "--steps", "5")
        assert result["ok"] and sorted(result["namespaces_cleaned"]) == sorted(left)
        assert run_namespaces(fleet.pid) == []
        assert all(process_gone(pid) for pid in orphans)
        assert foreign in netns.namespaces()
        assert all(h.namespace in netns.namespaces() for h in live.hosts.values())
    finally:
        live.remove()
        subprocess.run(["ip", "netns", "delete", foreign], check=False)
