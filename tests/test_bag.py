"""The rosbag2 writer of `bob-fleet --record` without a fleet: round trip, QoS, metadata, commits, refusals."""

import contextlib
import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.exceptions import EndOfFile
from mcap.records import Message as McapMessage
from mcap.stream_reader import StreamReader
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader, WriterError
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Float64MultiArray

from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.ros import messages, qos
from bob_interfaces.steps import StepClock
from bob_sim.ros.fleet.cli import main as fleet_main
from bob_sim.ros.recorder.bag import BagWriter, bag_qos
from bob_sim.ros.recorder.node import beacon_step, header_ns, modes_values, recorded_topics
from bob_sim.version import code_version

BEACON = "/bob_1/beacon"
RUN = {"seed": 7, "config": {"run": {"seed": 7}}, "version": code_version()}


def beacon_bytes(step: int, x: float) -> bytes:
    row = BeaconRow(1, step, x, -2.5, (0.5, 0.25, step - 1), True)
    return serialize_message(messages.beacon_rows_message([beacon_values(row)]))


def test_a_beacon_written_raw_deserialises_from_the_bag_with_its_connection_type(tmp_path: Path) -> None:
    chosen = {BEACON: qos.contract(2, 1)[BEACON]}
    bag = BagWriter(tmp_path / "bag", chosen, RUN)
    bag.write(bag.connections[BEACON], 3_000_000_000, beacon_bytes(3, 1.5))
    bag.close({"steps": 3})
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(tmp_path / "bag") as reader:
        (connection,) = reader.connections
        assert (connection.topic, connection.msgtype) == (BEACON, "std_msgs/msg/Float64MultiArray")
        assert connection.ext.offered_qos_profiles == [bag_qos(qos.STEP_QOS)]
        ((_, stamp, raw),) = list(reader.messages())
    decoded = store.deserialize_cdr(raw, connection.msgtype)
    assert stamp == 3_000_000_000
    assert list(decoded.data) == [1.0, 3.0, 1.5, -2.5, 1.0, 0.5, 0.25, 2.0, 1.0]
    assert [d.label for d in decoded.layout.dim] == ["beacon", ",".join(topics.BEACON_FIELDS)]
    (row,) = messages.read_beacon_rows(deserialize_message(raw, Float64MultiArray))  # the same bytes, for rclpy
    assert (row.sender, row.step, row.x, row.sighting, row.tracking) == (1, 3, 1.5, (0.5, 0.25, 2), True)


def test_the_metadata_carries_seed_config_version_and_topics(tmp_path: Path) -> None:
    chosen = recorded_topics(2, 1)
    bag = BagWriter(tmp_path / "bag", chosen, RUN)
    opened = json.loads((tmp_path / "bag" / "bob.json").read_text())
    assert opened["seed"] == 7 and opened["config"] == RUN["config"] and not opened["closed"]
    bag.write(bag.connections[BEACON], 1_000_000_000, beacon_bytes(1, 0.0))
    bag.close({"steps": 1})
    info = json.loads((tmp_path / "bag" / "bob.json").read_text())
    assert info["version"] == code_version() and info["closed"] and info["messages"] == 1
    assert list(info["topics"]) == list(chosen) and info["topics"][topics.SWARM_AGENTS]["qos"]["depth"] == 1000
    assert info["message_counts"][BEACON] == 1 and info["message_counts"][topics.CLOCK] == 0
    with Reader(tmp_path / "bag") as reader:
        custom = reader.storage.metadata.custom
    assert custom["bob.seed"] == "7" and json.loads(custom["bob.config"]) == RUN["config"]
    assert custom["bob.version"] == code_version()


def committed_stamps(bag: Path, storage: str) -> list[int]:
    """The stamps in a bag's storage file that lacks its closing (metadata.yaml; for MCAP its summary)."""
    if storage == "sqlite3":
        with Reader(bag / "bag.db3") as reader:  # the storage file opens on its own
            return [stamp for _, stamp, _ in reader.messages()]
    stamps = []
    with open(bag / "bag.mcap", "rb") as stream, contextlib.suppress(EndOfFile):  # a streaming MCAP reader
        for record in StreamReader(stream).records:  # up to the end of what was flushed
            if isinstance(record, McapMessage):
                stamps.append(record.log_time)
    return stamps


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_writer_killed_outright_keeps_what_it_committed(tmp_path: Path, storage: str) -> None:
    script = f"""
import os, signal, sys
sys.path.insert(0, {str(Path(__file__).parent)!r})
from test_bag import BEACON, RUN, beacon_bytes
from bob_interfaces.ros import qos
from bob_sim.ros.recorder.bag import BagWriter
topic = {{BEACON: qos.contract(2, 1)[BEACON]}}
bag = BagWriter(__import__("pathlib").Path({str(tmp_path / "bag")!r}), topic, RUN, {storage!r})
for step in range(1, 16):
    bag.write(bag.connections[BEACON], step * 10**9, beacon_bytes(step, 0.0))
    if step == 10:
        bag.commit()
os.kill(os.getpid(), signal.SIGKILL)
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == -signal.SIGKILL, done.stderr
    assert not (tmp_path / "bag" / "metadata.yaml").exists()
    assert not json.loads((tmp_path / "bag" / "bob.json").read_text())["closed"]
    assert committed_stamps(tmp_path / "bag", storage) == [step * 10**9 for step in range(1, 11)]


def test_a_bag_is_never_overwritten(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    BagWriter(tmp_path / "bag", recorded_topics(1, 1), RUN).close({})
    with pytest.raises(WriterError):
        BagWriter(tmp_path / "bag", recorded_topics(1, 1), RUN)
    assert fleet_main(["--agents", "3", "--k", "2", "--record", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert "--out" in error and str(tmp_path) in error and "bag" in error


def test_the_recorder_reads_stamps_from_serialized_bytes_and_survives_other_shapes() -> None:
    assert beacon_step(beacon_bytes(17, 3.0)) == 17
    inbox = serialize_message(messages.beacon_rows_message([[0, 5, 0, 0, 0, 0, 0, 0, 0], [2, 6, 0, 0, 0, 0, 0, 0, 0]]))
    assert beacon_step(inbox) == 6  # the last row's step
    odd = serialize_message(Float64MultiArray(data=[1.0, 0.5]))
    assert beacon_step(odd) is None and beacon_step(serialize_message(Float64MultiArray())) is None
    modes = serialize_message(messages.modes_message(42, [0, 1, 255]))
    assert modes_values(modes, 3) == (42, 0, 1, 255)
    assert modes_values(modes, 2) is None and modes_values(modes, 30) is None
    stamp = messages.step_stamp(StepClock(0.5), 7)
    assert header_ns(serialize_message(messages.twist_stamped(0.1, 0.2, stamp))) == 3_500_000_000


def test_recorded_topics_follow_the_contract_with_clock_last() -> None:
    chosen = recorded_topics(3, 2)
    contract = qos.contract(3, 2)
    assert all(chosen[name] == contract[name] for name in chosen if name != "/rosout")
    assert topics.DIAGNOSTICS in chosen and chosen["/rosout"][0] == "rcl_interfaces/msg/Log"  # a failsafe's story
    assert list(chosen)[-1] == topics.CLOCK
    assert "/bob_2/beacon" in chosen and "/bob_2/inbox" not in chosen and "/target_1/contacts" not in chosen
    names = list(chosen)
    assert names.index("/bob_0/cmd_vel") < names.index("/bob_0/beacon")  # the hello topic comes last per buoy
    assert "/bob_0/pose" not in chosen and "/bob_0/pose" in recorded_topics(3, 2, poses=True)
    assert "/target_0/pose" in chosen
