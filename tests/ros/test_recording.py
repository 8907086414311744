"""`bob-fleet --record` on real fleets: the bag replays the run and its metrics, and survives interruptions."""

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import threading
import time
from pathlib import Path

import pytest
import yaml
from conftest import PY, domain_env, run_fleet, run_fleet_as, start_fleet, wait_for_json
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from bob_interfaces import topics
from bob_metrics.metrics import TrackingMetrics
from bob_sim.ros.fleet.run import FleetRun
from bob_sim.ros.recorder.bag import bag_qos
from bob_sim.ros.recorder.node import recorded_topics

AGENTS, TARGETS, STEPS = 5, 2, 200
SMALL = ["--agents", str(AGENTS), "--k", "2", "--targets", str(TARGETS), "--arena", "8", "--record"]
NS = 1_000_000_000  # one step of sim time
STORE = get_typestore(Stores.ROS2_JAZZY)
LOGS = (topics.DIAGNOSTICS, "/rosout")  # on their nodes' clocks, not one a step
PER_STEP = [name for name in recorded_topics(AGENTS, TARGETS) if not name.endswith(f"/{topics.MODE}")
            and name not in LOGS]  # fmt: skip


def read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Every topic's (bag time, deserialised message) in bag order; an empty list for a silent topic."""
    with Reader(path) as reader:
        messages: dict[str, list] = {c.topic: [] for c in reader.connections}
        for connection, stamp, raw in reader.messages():
            messages[connection.topic].append((stamp, STORE.deserialize_cdr(raw, connection.msgtype)))
    return messages


def wait_for_committed_steps(run_dir: Path, steps: int, timeout: float = 120) -> None:
    """Poll the bag until `steps` /clock messages are committed (the fleet is well under way).

    Each poll queries a copy of the storage file: a reader on the live file would hold a lock that
    stalls the recorder's commit (and so its subscriptions)."""
    query = "SELECT count(*) FROM messages JOIN topics ON topics.id = messages.topic_id WHERE name = ?"
    copy = run_dir.parent / "poll.db3"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            shutil.copyfile(run_dir / "bag" / "bag.db3", copy)
            with sqlite3.connect(copy) as db:
                if db.execute(query, (topics.CLOCK,)).fetchone()[0] >= steps:
                    return
        except (OSError, sqlite3.Error):
            pass  # not created yet, or copied in the middle of a write
        time.sleep(0.2)
    raise AssertionError(f"fewer than {steps} steps were committed to the bag within {timeout} s")


def steps_of(records: list[tuple[int, object]]) -> list[int]:
    return [stamp // NS for stamp, _ in records]


def recompute(bag: dict[str, list], radius: float) -> list[tuple[float, float]]:
    """Xi and Theta after each step, from the recorded snapshots and modes paired by step (as the metrics node)."""
    agents = {stamp // NS: [(p.position.x, p.position.y) for p in m.poses] for stamp, m in bag[topics.SWARM_AGENTS]}
    targets = {stamp // NS: [(p.position.x, p.position.y) for p in m.poses] for stamp, m in bag[topics.SWARM_TARGETS]}
    modes = {int(m.data[0]): [int(x) for x in m.data[1:]] for _, m in bag[topics.SWARM_MODES]}
    metrics, running = TrackingMetrics(TARGETS), []
    for step in sorted(modes):
        live = [p for p, mode in zip(agents[step], modes[step], strict=True) if mode != topics.DEAD]
        covered = [any((tx - x) ** 2 + (ty - y) ** 2 <= radius * radius for x, y in live) for tx, ty in targets[step]]
        metrics.record(covered, [mode == topics.TRACK for mode in modes[step] if mode != topics.DEAD])
        running.append((metrics.xi, metrics.theta))
    return running


def test_a_recorded_bag_holds_every_step_and_reproduces_the_metrics(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    result = run_fleet(run_dir, *SMALL, "--steps", str(STEPS), "--seed", "3")
    assert result["ok"] and result["steps"] == STEPS
    assert result["bag"]["path"] == str(run_dir / "bag") and result["bag"]["closed"] and result["bag"]["complete"]
    bag = read_bag(run_dir / "bag")

    expected = recorded_topics(AGENTS, TARGETS)
    with Reader(run_dir / "bag") as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == {n: t for n, (t, _) in expected.items()}
        for connection in reader.connections:
            assert connection.ext.offered_qos_profiles == [bag_qos(expected[connection.topic][1])]
    for name in PER_STEP:  # one message per step, stamped with it, in order
        assert steps_of(bag[name]) == list(range(1, STEPS + 1)), name
    for i in range(AGENTS):
        assert bag[f"{topics.buoy_namespace(i)}/{topics.MODE}"], f"no mode of buoy {i}"
        for stamp, beacon in bag[f"{topics.buoy_namespace(i)}/{topics.BEACON}"]:
            assert (beacon.data[0], beacon.data[1]) == (i, stamp // NS)  # sender, and its step = the bag time
    for name, records in bag.items():
        if expected[name][0] in ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/TwistStamped"):
            assert all(m.header.stamp.sec * NS + m.header.stamp.nanosec == stamp for stamp, m in records), name

    running = recompute(bag, result["config"]["world"]["sensing_radius"])
    assert len(running) == STEPS and running[-1] == (result["xi"], result["theta"])
    xis, thetas = ([m.data for _, m in bag[name]] for name in (topics.METRICS_XI, topics.METRICS_THETA))
    published = list(zip(xis, thetas, strict=True))
    assert published == running  # the metrics node's value at every step
    assert 0 < result["xi"] < 1 and 0 < result["theta"] < 1  # the run did track: the comparison bites

    agent_statuses = {s.name for _, array in bag[topics.DIAGNOSTICS] for s in array.status}
    assert {f"{topics.buoy_namespace(i)}/agent" for i in range(AGENTS)} <= agent_statuses
    info = json.loads((run_dir / "bag" / "bob.json").read_text())
    assert info["seed"] == 3 and info["config"] == result["config"] and info["version"] == result["version"]
    assert set(info["topics"]) == set(expected) and info["closed"] and info["steps"] == STEPS
    assert info["messages"] == sum(len(records) for records in bag.values())


def frozen_at_start(node: str, resumed: list[float]) -> type[FleetRun]:
    """A FleetRun whose `node` process (recorder or metrics) is stopped for 3 s right after spawning;
    `resumed` gets the time it runs again."""

    def resume(pid: int) -> None:
        resumed.append(time.time())
        os.kill(pid, signal.SIGCONT)

    class Frozen(FleetRun):
        def start(self, params: Path) -> None:
            super().start(params)
            pid = getattr(self, node).pid
            os.kill(pid, signal.SIGSTOP)
            threading.Timer(3.0, resume, (pid,)).start()

    return Frozen


@pytest.mark.parametrize("node", ["recorder", "metrics"])
def test_the_world_waits_for_a_late_reader(tmp_path: Path, node: str) -> None:
    """The recorder or the metrics node is frozen for 3 s after spawning: step 1 must wait for it (the other
    reader of the snapshots does not count for it), the bag lose nothing and the metrics count every step."""
    resumed: list[float] = []
    run_dir = tmp_path / "run"
    argv = [*SMALL, "--steps", "100", "--out", str(run_dir), "--json"]
    assert run_fleet_as(frozen_at_start(node, resumed), argv)[0] == 0
    result = json.loads((run_dir / "run.json").read_text())
    assert result["ok"] and result["bag"]["complete"]
    assert resumed and (run_dir / "fleet.json").stat().st_mtime >= resumed[0]  # ready only once it ran again
    assert json.loads((run_dir / "metrics.json").read_text())["steps"] == 100
    bag = read_bag(run_dir / "bag")
    for name in PER_STEP:
        assert steps_of(bag[name]) == list(range(1, 101)), name


def assert_contiguous_up_to(bag: dict[str, list], last: int) -> None:
    """Every per-step topic holds steps 1..n without a gap, n <= `last` (the last /clock); the world's and
    the nodes' topics reach at least `last` - 2 (a step under way), the metrics (which may lag) at least 1."""
    for name in PER_STEP:
        steps = steps_of(bag[name])
        lowest = 1 if name in (topics.METRICS_XI, topics.METRICS_THETA) else last - 2
        assert steps == list(range(1, len(steps) + 1)) and lowest <= len(steps) <= last, (name, steps[-3:], last)


@pytest.mark.parametrize("fault", ["sigint_to_bob_fleet", "sigkill_to_the_world"])
def test_an_interrupted_recording_leaves_a_closed_bag_up_to_the_last_step(tmp_path: Path, fault: str) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, *SMALL, "--steps", "1000000")
    info = wait_for_json(run_dir / "fleet.json")
    wait_for_committed_steps(run_dir, 20)
    if fault == "sigint_to_bob_fleet":
        fleet.send_signal(signal.SIGINT)
    else:
        os.kill(info["processes"]["world"]["pid"], signal.SIGKILL)
    out, err = fleet.communicate(timeout=120)
    assert fleet.returncode == (130 if fault == "sigint_to_bob_fleet" else 1), out[-2000:] + err[-2000:]
    result = json.loads(out)
    assert not result["ok"] and result["bag"]["closed"] and not result["bag"]["complete"]
    bag = read_bag(run_dir / "bag")
    last = len(bag[topics.CLOCK])
    assert last > 10 and last == result["bag"]["steps"]
    if fault == "sigint_to_bob_fleet":  # the world reported how far it got
        assert result["steps"] - 1 <= last <= result["steps"]
    assert_contiguous_up_to(bag, last)


def test_a_killed_recorder_loses_only_what_was_not_yet_committed(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, *SMALL, "--steps", "1000000")
    info = wait_for_json(run_dir / "fleet.json")
    wait_for_committed_steps(run_dir, 20)
    os.kill(info["processes"]["recorder"]["pid"], signal.SIGKILL)
    time.sleep(0.5)
    fleet.send_signal(signal.SIGINT)
    out, err = fleet.communicate(timeout=120)
    assert fleet.returncode == 130, out[-2000:] + err[-2000:]
    result = json.loads(out)
    assert not result["bag"]["closed"] and not (run_dir / "bag" / "metadata.yaml").exists()
    bag = read_bag(run_dir / "bag" / "bag.db3")  # the storage file opens without metadata.yaml
    last = len(bag[topics.CLOCK])
    assert 0 < last < result["steps"]  # committed once a second: at least the first second is in
    assert_contiguous_up_to(bag, last)


def test_an_mcap_recording_holds_every_step_and_reads_with_an_independent_reader(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    argv = [*SMALL, "--steps", "100", "--seed", "2", "--storage", "mcap", "--out", str(run_dir), "--json"]
    assert run_fleet_as(FleetRun, argv)[0] == 0
    result = json.loads((run_dir / "run.json").read_text())
    assert result["ok"] and result["bag"]["complete"]
    storage = run_dir / "bag" / "bag.mcap"
    assert storage.is_file() and not (run_dir / "bag" / "bag.db3").exists()
    metadata = yaml.safe_load((run_dir / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert metadata["storage_identifier"] == "mcap"
    bag = read_bag(run_dir / "bag")
    for name in PER_STEP:
        assert steps_of(bag[name]) == list(range(1, 101)), name
    running = recompute(bag, result["config"]["world"]["sensing_radius"])
    assert running[-1] == (result["xi"], result["theta"])
    with open(storage, "rb") as stream:  # the MCAP project's own reader
        counts: dict[str, int] = {}
        for _, channel, _ in make_reader(stream).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    info = json.loads((run_dir / "bag" / "bob.json").read_text())
    assert counts == {k: v for k, v in info["message_counts"].items() if v}
    assert info["format"].startswith("rosbag2 version 9, mcap storage")


OPERATOR = """
import time, rclpy
rclpy.init()
node = rclpy.create_node("operator")
for n in range(8):  # a line every 0.3 s while discovery finds the recorder
    node.get_logger().warning(f"operator command {n}: hold all")
    rclpy.spin_once(node, timeout_sec=0.3)
"""


def test_a_recorded_bag_holds_the_fleets_diagnostics_and_log_lines(tmp_path: Path) -> None:
    """/diagnostics (every agent's status) and /rosout (here an operator's log line, as a gate's change of
    rule or an operator command would be) are in the bag, on the run's timeline."""
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, *SMALL, "--steps", "300", "--mode", "realtime", "--rate", "20")
    info = wait_for_json(run_dir / "fleet.json")
    operator = subprocess.run([PY, "-c", OPERATOR], env=domain_env(info["domain_id"]), capture_output=True, text=True,
                              timeout=60)  # fmt: skip
    out, err = fleet.communicate(timeout=300)
    assert fleet.returncode == 0 and operator.returncode == 0, out[-2000:] + err[-2000:] + operator.stderr[-2000:]
    bag = read_bag(run_dir / "bag")
    lines = [(stamp, line) for stamp, line in bag["/rosout"] if line.name == "operator"]
    assert lines and all(line.msg.endswith(": hold all") for _, line in lines), bag["/rosout"][:5]
    assert all(0 <= stamp <= 300 * NS for stamp, _ in lines)  # on the run's timeline
    statuses = {status.name for _, array in bag[topics.DIAGNOSTICS] for status in array.status}
    assert {f"{topics.buoy_namespace(i)}/agent" for i in range(AGENTS)} | {"/world"} <= statuses
