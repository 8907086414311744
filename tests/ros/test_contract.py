"""A 3-buoy fleet's topics, types and QoS match the documented contract, seen from an outside client."""

import json
import signal
import subprocess
from pathlib import Path

import pytest
from conftest import PY, domain_env, start_fleet, wait_for_json

from bob_interfaces import topics
from bob_interfaces.ros import qos

PROBE = Path(__file__).parent / "probe.py"
ECHOED = [
    "/bob_1/beacon", "/bob_1/inbox", "/bob_1/mode", "/bob_1/pose", "/target_0/pose", "/swarm/agents", "/swarm/modes",
    "/clock", "/metrics/xi",
]  # fmt: skip


def test_three_buoy_fleet_matches_the_topic_contract(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(
        run_dir, "--agents", "3", "--k", "2", "--arena", "4", "--mode", "realtime", "--rate", "20", "--steps", "100000"
    )
    try:
        info = wait_for_json(run_dir / "fleet.json")
        probe = subprocess.run(
            [PY, str(PROBE), *ECHOED], env=domain_env(info["domain_id"]), capture_output=True, text=True, timeout=180
        )
    finally:
        fleet.send_signal(signal.SIGTERM)
        fleet.communicate(timeout=60)
    assert probe.returncode == 0, probe.stderr[-2000:]
    report = json.loads(probe.stdout)
    expected = qos.contract(3, 1)
    for name, (kind, profile) in expected.items():
        assert report["topics"].get(name) == [kind], name
        publishers = report["qos"][name]
        assert publishers, f"{name} has no publisher"
        for publisher in publishers:
            assert publisher["reliability"] == profile.reliability.name, name
            assert publisher["durability"] == profile.durability.name, name
    fleet_topics = {n for n in report["topics"] if n not in ("/rosout", "/parameter_events")}
    assert fleet_topics == set(expected)
    assert {p["node"] for p in report["qos"]["/bob_1/beacon"]} == {"/bob_1/agent"}
    assert {p["node"] for p in report["qos"]["/bob_1/rejected"]} == {"/bob_1/agent"}  # counts, latched
    assert {p["node"] for p in report["qos"]["/bob_1/inbox"]} == {"/world"}

    messages = report["messages"]
    beacon = messages["/bob_1/beacon"]
    assert beacon["layout"]["dim"][1]["label"] == ",".join(topics.BEACON_FIELDS)
    assert len(beacon["data"]) == len(topics.BEACON_FIELDS) and beacon["data"][0] == 1.0
    inbox = messages["/bob_1/inbox"]
    assert len(inbox["data"]) % len(topics.BEACON_FIELDS) == 0
    assert {inbox["data"][r * 9] for r in range(len(inbox["data"]) // 9)} <= {0.0, 2.0}
    assert messages["/bob_1/mode"]["data"] in (topics.SEARCH, topics.TRACK)
    assert messages["/bob_1/pose"]["header"]["frame_id"] == topics.FRAME
    turns = [messages[n]["pose"]["orientation"] for n in ("/bob_1/pose", "/target_0/pose")]
    turns += [pose["orientation"] for pose in messages["/swarm/agents"]["poses"]]
    for turn in turns:  # the heading of each body's last move, as a yaw about z
        assert turn["x"] == turn["y"] == 0.0 and turn["z"] ** 2 + turn["w"] ** 2 == pytest.approx(1.0)
    assert sum(turn["w"] != 1.0 for turn in turns) >= 3  # moving bodies are turned (search moves every step)
    assert len(messages["/swarm/modes"]["data"]) == 1 + 3
    assert messages["/clock"]["clock"]["sec"] >= 1
    assert 0.0 <= messages["/metrics/xi"]["data"] <= 1.0
