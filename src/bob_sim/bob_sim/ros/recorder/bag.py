"""A rosbag2 bag (format version 9, sqlite3 or MCAP storage) written from serialized messages, with rosbags.

The bag opens with `ros2 bag info/play` on Jazzy, Foxglove and rosbags' Reader. Messages go in as
received (CDR bytes, no deserialisation). Writes are committed every `commit()`, so a process killed
outright loses only what came after the last commit; `close()` also writes metadata.yaml, which a
SIGKILL leaves missing. With sqlite3 the committed messages stay readable (rosbags opens
`<bag>/bag.db3` directly, and `ros2 bag reindex <bag>` rebuilds metadata.yaml). With MCAP a commit
closes the pending chunk and flushes it to the file, so the chunks are on disk, but the file lacks its
summary and footer until `close()`: a streaming MCAP reader reads it, an indexed one needs it
recovered first (`mcap recover`). Beside the bag, bob.json holds the run's seed, config, code version
and topics, written at open and completed at close.
"""

import json
from pathlib import Path

from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rosbags.interfaces import Connection, Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from bob_sim.ros.fleet import options

VERSION = 9  # the metadata format Jazzy writes
STORAGES = {name: StoragePlugin[name.upper()] for name in options.STORAGES}
EXTENSIONS = {"sqlite3": "db3", "mcap": "mcap"}
METADATA = "bob.json"


def bag_qos(profile: QoSProfile) -> Qos:
    """The rosbags form of an rclpy QoS profile (the policies' enum names are the same)."""

    def time(duration: Duration) -> QosTime:
        return QosTime(*divmod(duration.nanoseconds, 1_000_000_000))

    return Qos(
        history=QosHistory[profile.history.name],
        depth=profile.depth,
        reliability=QosReliability[profile.reliability.name],
        durability=QosDurability[profile.durability.name],
        deadline=time(profile.deadline),
        lifespan=time(profile.lifespan),
        liveliness=QosLiveliness[profile.liveliness.name],
        liveliness_lease_duration=time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


def qos_fields(profile: QoSProfile) -> dict[str, object]:
    return {
        "history": profile.history.name.lower(),
        "depth": profile.depth,
        "reliability": profile.reliability.name.lower(),
        "durability": profile.durability.name.lower(),
    }


class BagWriter:
    """One bag directory: a connection per topic (type and offered QoS), raw writes, commits, close."""

    def __init__(
        self, path: Path, topics: dict[str, tuple[str, QoSProfile]], run: dict[str, object], storage: str = "sqlite3"
    ) -> None:
        """Create the bag at `path` (which must not exist) with `storage` (a key of STORAGES); `run` (seed,
        config, version, ...) goes into bob.json and the seed, config and version into the bag's own
        metadata (custom_data)."""
        self.path = path
        self.closed = False
        self.storage = storage
        self.writer = Writer(path, version=VERSION, storage_plugin=STORAGES[storage])
        self.writer.set_custom_data("bob.seed", str(run["seed"]))
        self.writer.set_custom_data("bob.version", str(run["version"]))
        self.writer.set_custom_data("bob.config", json.dumps(run["config"], sort_keys=True))
        self.writer.open()
        store = get_typestore(Stores.ROS2_JAZZY)
        self.connections: dict[str, Connection] = {
            name: self.writer.add_connection(name, msgtype, typestore=store, offered_qos_profiles=[bag_qos(qos)])
            for name, (msgtype, qos) in topics.items()
        }
        self.commit()
        self.info: dict[str, object] = {
            **run,
            "bag": str(path),
            "format": f"rosbag2 version {VERSION}, {storage} storage ({path.name}.{EXTENSIONS[storage]}), CDR",
            "topics": {name: {"type": t, "qos": qos_fields(q)} for name, (t, q) in topics.items()},
            "closed": False,
        }
        self._write_info()

    def write(self, connection: Connection, timestamp_ns: int, data: bytes) -> None:
        if not self.closed:  # messages still in flight after close are dropped
            self.writer.write(connection, timestamp_ns, data)

    def commit(self) -> None:
        """Make everything written so far durable (rosbags' writers otherwise keep it until close)."""
        if self.closed:
            return
        storage = self.writer.storage
        if self.storage == "sqlite3":
            storage.conn.commit()
        else:  # MCAP: the pending chunk goes to the file
            if storage.chunk.bio.tell():
                storage.close_chunk()
            storage.bio.flush()

    def close(self, summary: dict[str, object]) -> None:
        """Commit, write metadata.yaml, and complete bob.json with `summary` and the message counts."""
        if self.closed:
            return
        self.closed = True
        self.writer.close()
        counts = {c.topic: self.writer.counts[c.id] for c in self.connections.values()}
        self.info.update(summary, closed=True, messages=sum(counts.values()), message_counts=counts)
        self._write_info()

    def _write_info(self) -> None:
        tmp = self.path / f"{METADATA}.tmp"
        tmp.write_text(json.dumps(self.info, indent=2) + "\n")
        tmp.replace(self.path / METADATA)
