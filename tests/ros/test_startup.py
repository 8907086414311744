"""Start-up that is proven: each process's own DDS profile, and /dev/shm left clean by SIGKILLed runs."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

from conftest import PY, process_gone, run_fleet, run_fleet_as, start_fleet, wait_for_json

from bob_sim.ros.fleet import processes, run, shm_files
from bob_sim.ros.fleet.dds_profile import MAX_PARTICIPANTS, profile_xml

SMALL = ["--agents", "3", "--k", "2", "--arena", "8"]


def test_every_process_has_its_own_participant_id_and_the_world_a_segment_sized_from_the_fleet(tmp_path) -> None:
    result = run_fleet(tmp_path / "run", *SMALL, "--steps", "20")
    assert result["ok"]
    profiles = sorted((tmp_path / "run" / "dds").glob("*.xml"))
    assert len(profiles) == result["processes"] == 3 + 1 + 1 + 1  # bob_0..2, world, metrics, target_0
    ids = sorted(int(p.read_text().split("<participantID>")[1].split("<")[0]) for p in profiles)
    assert ids == list(range(len(profiles)))
    assert result["startup_respawns"] == [] and result["killed_at_teardown"] == []
    assert profile_xml(0, 2**20) in {p.read_text() for p in profiles}  # the world: id 0, 1 MiB for 3 buoys


def test_the_files_of_a_sigkilled_run_are_removed_at_the_next_start_and_no_others(tmp_path: Path) -> None:
    run_dir = tmp_path / "killed"
    fleet = start_fleet(run_dir, *SMALL, "--steps", "1000000")
    info = wait_for_json(run_dir / "fleet.json")
    registry = shm_files.REGISTRY_DIR / f"{fleet.pid}.json"
    files = json.loads(registry.read_text())["files"]
    assert any(n.startswith("fastrtps_port") for n in files) and sum(n.endswith("_el") for n in files) >= 6
    os.kill(fleet.pid, signal.SIGKILL)  # the orchestrator first, so nobody stops the nodes gracefully
    for process in info["processes"].values():
        os.killpg(process["pid"], signal.SIGKILL)
    fleet.wait()
    deadline = time.monotonic() + 30
    while not all(process_gone(p["pid"]) for p in info["processes"].values()) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [n for n in files if (shm_files.SHM / n).exists()]
    assert left, "a SIGKILLed fleet left nothing to clean: the test would prove nothing"
    # Another program's file, and a registered name that another program has since created anew: a
    # participant's segment, as its name is random (ports 7000 and up are any run's, so the next run's
    # Fast DDS may itself take over such a port's lock file).
    foreign = shm_files.SHM / f"fastrtps_bobtest{os.getpid()}_el"
    reused = shm_files.SHM / next(n for n in left if not n.startswith(("sem.", "fastrtps_port")))
    try:
        foreign.write_text("")
        reused.unlink()
        reused.write_text("")
        result = run_fleet(tmp_path / "next", *SMALL, "--steps", "10")
        assert result["ok"] and result["shm_files_cleaned"] >= len(left) - 1
        assert [n for n in left if (shm_files.SHM / n).exists()] == [reused.name]
        assert foreign.exists() and not registry.exists()
    finally:
        foreign.unlink(missing_ok=True)
        reused.unlink(missing_ok=True)


def test_a_node_with_matched_endpoints_that_hears_nothing_fails_the_start_up(tmp_path, monkeypatch) -> None:
    """bob_1 matches every endpoint but drops its inbox: without a round trip the world would start and
    lose it at step 1; with it, the run fails before step 1, naming bob_1."""

    def spawn(name: str, command: list[str], *rest):
        if name == "bob_1":
            command = [PY, str(Path(__file__).parent / "deaf_agent.py"), *command[3:]]
        return processes.spawn(name, command, *rest)

    monkeypatch.setattr(run, "spawn", spawn)
    argv = [*SMALL, "--steps", "50", "--startup-timeout", "8", "--out", str(tmp_path / "run"), "--json"]
    status, _ = run_fleet_as(run.FleetRun, argv)
    result = json.loads((tmp_path / "run" / "run.json").read_text())
    assert status == 1 and result["steps"] == 0
    assert result["failure"] == "not ready in time: bob_1"
    assert [r["process"] for r in result["startup_respawns"]] == ["bob_1"]  # tried once more, deaf again
    shm = json.loads((tmp_path / "run" / "startup-shm.json").read_text())  # the failed start-up's evidence
    assert any(n.startswith("fastrtps_port") for n in shm["held_open"]["bob_1"])
    assert set(shm["held_open"]["world"]) <= set(shm["files"]) and len(shm["held_open"]) == 6
    log = (tmp_path / "run" / "logs" / "bob_1.log").read_text()
    assert "Traceback" not in log  # the deaf agent ran: it was the round trip that stopped the run


def test_a_process_stalled_at_start_up_is_started_again_once_and_the_run_completes(tmp_path, monkeypatch) -> None:
    """bob_1's process blocks at its first start; at min(30 s, timeout / 4) = 10 s of start-up, the
    other nodes ready, bob-fleet kills it and starts it again, and the run completes."""

    def spawn(name: str, command: list[str], *rest):
        if name == "bob_1":
            command = [PY, str(Path(__file__).parent / "stall_once.py"), str(tmp_path / "stalled"), *command]
        return processes.spawn(name, command, *rest)

    monkeypatch.setattr(run, "spawn", spawn)
    argv = [*SMALL, "--steps", "20", "--startup-timeout", "40", "--out", str(tmp_path / "run"), "--json"]
    status, _ = run_fleet_as(run.FleetRun, argv)
    result = json.loads((tmp_path / "run" / "run.json").read_text())
    assert status == 0 and result["ok"] and result["steps"] == 20
    assert [(r["process"], r["reason"]) for r in result["startup_respawns"]] == [("bob_1", "not ready")]
    assert 10 <= result["startup_respawns"][0]["after_s"] < 40 and result["startup_s"] > 10
    assert (tmp_path / "run" / "logs" / "bob_1.startup-respawn.log").exists()
    # Started again with a participant id no process of the run had: the highest one, far from the ports
    # of its first id (0..5 are the run's six processes).
    profile = (tmp_path / "run" / "dds" / "bob_1.xml").read_text()
    assert result["startup_respawns"][0]["participant"] == MAX_PARTICIPANTS - 1
    assert f"<participantID>{MAX_PARTICIPANTS - 1}<" in profile


def test_processes_waiting_for_an_unborn_port_are_started_again_and_the_port_removed(tmp_path, monkeypatch) -> None:
    """The metrics process and bob_1's hold an empty port file open, as participants do that wait inside
    Fast DDS for a port whose creator died: both are killed within seconds (not after the 10 s of the
    not-ready rule), the port is removed, and the run completes."""
    port = shm_files.SHM / f"fastrtps_port{60000 + os.getpid() % 5000}"

    def spawn(name: str, command: list[str], *rest):
        if name in ("bob_1", "metrics"):
            stall = [str(Path(__file__).parent / "stall_once.py"), str(tmp_path / name), "--holding", str(port)]
            command = [PY, *stall, *command]
        return processes.spawn(name, command, *rest)

    monkeypatch.setattr(run, "spawn", spawn)
    argv = [*SMALL, "--steps", "20", "--startup-timeout", "40", "--out", str(tmp_path / "run"), "--json"]
    try:
        status, _ = run_fleet_as(run.FleetRun, argv)
        assert not port.exists()
    finally:
        port.unlink(missing_ok=True)
    result = json.loads((tmp_path / "run" / "run.json").read_text())
    assert status == 0 and result["ok"] and result["steps"] == 20
    respawns = result["startup_respawns"]
    assert sorted(r["process"] for r in respawns) == ["bob_1", "metrics"]
    assert {r["reason"] for r in respawns} == {"blocked on an unborn port"} and max(r["after_s"] for r in respawns) < 10


def test_a_world_stuck_before_it_reports_fails_the_run_instead_of_hanging_it(tmp_path, monkeypatch) -> None:
    """A world process that never reports (as one blocked inside Fast DDS's participant creation was seen
    to) ends the run once the start-up timeout and a grace have passed, naming the world's log."""

    def spawn(name: str, command: list[str], *rest):
        if name == "world":
            command = [PY, "-c", "import time; time.sleep(600)"]
        return processes.spawn(name, command, *rest)

    monkeypatch.setattr(run, "spawn", spawn)
    monkeypatch.setattr(run, "WORLD_REPORT_GRACE_S", 2.0)
    argv = [*SMALL, "--steps", "50", "--startup-timeout", "3", "--out", str(tmp_path / "run"), "--json"]
    status, _ = run_fleet_as(run.FleetRun, argv)
    result = json.loads((tmp_path / "run" / "run.json").read_text())
    assert status == 1 and result["steps"] == 0 and not result["ok"]
    assert result["failure"].startswith("the world reported neither ready nor a failed start-up within")
    assert "world.log" in result["failure"]


def test_consecutive_start_ups_with_the_default_gap_have_no_deaf_lost_or_dead_node() -> None:
    """A short run of scripts/soak_fleet.py (its full 100-start run is in the README): six fleets of 10 to
    15 buoys, 1, 5 or 10 agents per process, started one after another with bob-fleet's default gap."""
    soak = Path(__file__).resolve().parents[2] / "scripts" / "soak_fleet.py"
    done = subprocess.run([PY, str(soak), "--starts", "6", "--json"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert summary["starts"] == 6 and summary["spawn_gap_s"] is None, summary
    counts = {key: summary[key] for key in ("with_deaf_node", "with_lost_node", "with_dead_process", "failed")}
    assert counts == dict.fromkeys(counts, 0), summary["runs"]
