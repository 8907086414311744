"""A recorded run for the browser view: frames and Xi/Theta read from a bob-fleet --record bag.

The bag's /swarm/agents, /swarm/targets and /swarm/modes go through the same FrameAssembler as a live
view; the k-th /metrics/xi and /metrics/theta are stamped with step k (bob_sim.ros.recorder.node). The
sim time of a step is that of the first /swarm/agents stamp, step 1, since a recording holds every
step from the first. `Replay` plays the frames into a Feed at `rate` steps a second, and starts over
after the last one.
"""

import json
import threading
from dataclasses import dataclass
from pathlib import Path

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from bob_interfaces import readings, topics
from bob_interfaces.steps import NS_PER_S, StepClock
from bob_interfaces.validation import ParameterError
from bob_sim.viewing.frames import Frame, FrameAssembler
from bob_sim.viewing.server import Feed

SNAPSHOTS = {topics.SWARM_AGENTS: "agents", topics.SWARM_TARGETS: "targets", topics.SWARM_MODES: "modes"}
METRICS = (topics.METRICS_XI, topics.METRICS_THETA)
RESTART_PAUSE_S = 2.0


@dataclass
class Recording:
    config: dict
    frames: list[Frame]
    series: dict[int, tuple[float, float]]  # step -> (xi, theta)


def find_bag(path: Path) -> Path:
    """The bag at `path`: a bag directory, its storage file, or a run directory holding bag/."""
    if (path / "bag").is_dir() and not (path / "metadata.yaml").exists():
        path = path / "bag"
    if (path.is_dir() and (path / "metadata.yaml").exists()) or path.is_file():
        return path
    raise ParameterError("BAG", str(path), "a bag written by bob-fleet --record (its directory, or the run's)")


def read_recording(path: Path, trail: int = 20) -> Recording:
    bag = find_bag(path)
    store = get_typestore(Stores.ROS2_JAZZY)
    frames, assembler = [], FrameAssembler(trail)
    metric_values: dict[str, dict[int, float]] = {name: {} for name in METRICS}
    clock: StepClock | None = None
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic in SNAPSHOTS or c.topic in METRICS]
        for connection, stamp, raw in reader.messages(connections=wanted):
            msg = store.deserialize_cdr(raw, connection.msgtype)
            if connection.topic in METRICS:
                metric_values[connection.topic][stamp] = float(msg.data)
                continue
            if connection.topic == topics.SWARM_MODES:
                step, values = readings.modes(msg.data)
            else:
                clock = clock or StepClock(stamp / NS_PER_S)  # the first snapshot is step 1
                ns = stamp_ns(msg.header.stamp)
                points = [(p.position.x, p.position.y) for p in msg.poses]
                step, values = readings.positions(ns, msg.header.frame_id, points, clock)
            frame = assembler.add(SNAPSHOTS[connection.topic], step, values)
            if frame is not None:
                frames.append(frame)
        custom = reader.storage.metadata.custom
    xis, thetas = (metric_values[name] for name in METRICS)
    step_ns = clock.ns_per_step if clock else NS_PER_S
    series = {ns // step_ns: (xi, thetas[ns]) for ns, xi in xis.items() if ns in thetas}
    return Recording(_config(bag, custom), frames, series)


def stamp_ns(stamp) -> int:
    """A recorded header stamp (rosbags' builtin_interfaces/Time) in ns."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def _config(bag: Path, custom: dict | None) -> dict:
    """The run's config: from bob.json beside the bag's storage, else the bag's own metadata."""
    info = (bag if bag.is_dir() else bag.parent) / "bob.json"
    try:
        return json.loads(info.read_text())["config"]
    except (OSError, ValueError, KeyError):
        pass
    if custom and "bob.config" in custom:
        return json.loads(custom["bob.config"])
    raise ParameterError("BAG", str(bag), "a bag with its run's config (bob.json or the bob.config metadata)")


class Replay:
    """Plays a recording into a feed, `rate` steps a second, in a thread; over again after the end."""

    def __init__(self, recording: Recording, feed: Feed, rate: float) -> None:
        self.recording, self.feed, self.rate = recording, feed, rate
        self.stopped = threading.Event()
        self.thread = threading.Thread(target=self._play, name="replay", daemon=True)

    def start(self) -> "Replay":
        self.thread.start()
        return self

    def stop(self) -> None:
        self.stopped.set()

    def _play(self) -> None:
        series = self.recording.series
        while not self.stopped.is_set():
            for frame in self.recording.frames:
                self.feed.put_frame(frame.as_dict())
                if frame.step in series:
                    self.feed.put_metrics(frame.step, *series[frame.step])
                if self.stopped.wait(1.0 / self.rate):
                    return
            if self.stopped.wait(RESTART_PAUSE_S):
                return
            self.feed.reset()
