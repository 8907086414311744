"""The metrics node: Xi and Theta of a running fleet, from the world's snapshots and the buoys' modes.

Step t is recorded once the snapshot of its start (/swarm/agents, /swarm/targets) and the modes the
buoys recorded at it (/swarm/modes, relayed from their beacons) have all arrived; a dead buoy
(mode 255) neither covers nor counts. Running values go to /metrics/xi and /metrics/theta, progress
to stdout as JSON lines, and a summary to `out_file` when the run ends.
"""

import json
import sys
import time
from pathlib import Path

from geometry_msgs.msg import PoseArray
from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float64, String, UInt32MultiArray

from bob_interfaces import messages, spinning, topics
from bob_interfaces.ros_params import declare, floating, integer, text
from bob_metrics.metrics import TrackingMetrics

PARAMETERS = {
    "targets": integer(1, "number of targets J", 1, 1_000_000),
    "sensing_radius": floating(1.0, "coverage radius rho", 1e-9),
    "steps": integer(1000, "steps of the run; the summary is written after the last", 1, 2**62),
    "window": integer(1000, "steps per window of the series", 1, 2**62),
    "seconds_per_step": floating(1.0, "sim time per step", 1e-9),
    "out_file": text("", "where to write the summary JSON"),
    "progress_every": floating(1.0, "seconds between progress events", 0.05, 3600.0),
    "agents": integer(0, "buoys whose rejection counts (/bob_<i>/rejected) go into the summary", 0, 1_000_000),
}


class MetricsNode(Node):
    def __init__(self) -> None:
        super().__init__("metrics")
        value = declare(self, PARAMETERS)
        self.radius, self.steps = value["sensing_radius"], value["steps"]
        self.out_file = Path(value["out_file"]) if value["out_file"] else None
        self.progress_every = value["progress_every"]
        self.step_clock = messages.StepClock(value["seconds_per_step"])
        self.metrics = TrackingMetrics(value["targets"], value["window"])
        self.parts: dict[int, dict[str, object]] = {}
        self.last = 0
        self.last_progress = 0.0
        self.rejected: dict[str, int] = {}
        self.finished = False
        qos = topics.SNAPSHOT_QOS
        self.xi_pub = self.create_publisher(Float64, topics.METRICS_XI, qos)
        self.theta_pub = self.create_publisher(Float64, topics.METRICS_THETA, qos)
        self.create_subscription(PoseArray, topics.SWARM_AGENTS, lambda m: self.on_snapshot("agents", m), qos)
        self.create_subscription(PoseArray, topics.SWARM_TARGETS, lambda m: self.on_snapshot("targets", m), qos)
        self.create_subscription(UInt32MultiArray, topics.SWARM_MODES, self.on_modes, qos)
        self.agents_rejected: dict[str, dict[str, int]] = {}
        for i in range(value["agents"]):
            name = topics.buoy_namespace(i)
            self.create_subscription(
                String, f"{name}/{topics.REJECTED}", lambda m, b=name[1:]: self.on_agent_rejected(b, m),
                topics.LATCHED_QOS,
            )  # fmt: skip

    def on_snapshot(self, name: str, msg: PoseArray) -> None:
        try:
            step, points = messages.read_pose_array(msg, self.step_clock)
        except messages.MessageError as error:
            self.rejected[error.reason] = self.rejected.get(error.reason, 0) + 1
            return
        self.store(step, name, points)

    def on_agent_rejected(self, buoy: str, msg: String) -> None:
        """A buoy's latest counts of the inputs it rejected, {reason: count} as JSON."""
        try:
            counts = json.loads(msg.data)
            if not isinstance(counts, dict) or not all(isinstance(v, int) for v in counts.values()):
                raise ValueError("not a {reason: count} object")
        except ValueError:
            self.rejected["agent_counts_malformed"] = self.rejected.get("agent_counts_malformed", 0) + 1
            return
        self.agents_rejected[buoy] = {str(k): v for k, v in counts.items()}

    def on_modes(self, msg: UInt32MultiArray) -> None:
        try:
            step, modes = messages.read_modes(msg)
        except messages.MessageError as error:
            self.rejected[error.reason] = self.rejected.get(error.reason, 0) + 1
            return
        self.store(step, "modes", modes)

    def store(self, step: int, name: str, value: object) -> None:
        if step <= self.last:
            return
        self.parts.setdefault(step, {})[name] = value
        while (got := self.parts.get(self.last + 1)) and len(got) == 3:
            del self.parts[self.last + 1]
            self.last += 1
            self.record(got["agents"], got["targets"], got["modes"])

    def record(self, agents: list, targets: list, modes: list[int]) -> None:
        r2 = self.radius * self.radius
        live = [p for p, mode in zip(agents, modes, strict=False) if mode != topics.DEAD]
        covered = [any((tx - ax) * (tx - ax) + (ty - ay) * (ty - ay) <= r2 for ax, ay in live) for tx, ty in targets]
        self.metrics.record(covered, [mode == topics.TRACK for mode in modes if mode != topics.DEAD])
        self.xi_pub.publish(Float64(data=self.metrics.xi))
        self.theta_pub.publish(Float64(data=self.metrics.theta))
        now = time.monotonic()
        if now - self.last_progress >= self.progress_every or self.last == self.steps:
            self.last_progress = now
            print(
                json.dumps({"event": "metrics", "step": self.last, "xi": self.metrics.xi, "theta": self.metrics.theta}),
                flush=True,
            )
        if self.last == self.steps:
            self.finish()
            # The last values must reach their readers (bob-fleet --record's recorder) before this
            # process exits: a bag was seen to miss them otherwise. Without readers this returns at once.
            for publisher in (self.xi_pub, self.theta_pub):
                publisher.wait_for_all_acked(Duration(seconds=1.0))

    def finish(self) -> None:
        if self.finished:
            return
        self.finished = True
        summary = {
            "xi": self.metrics.xi,
            "theta": self.metrics.theta,
            "steps": self.metrics.total.steps,
            "complete": self.metrics.total.steps == self.steps,
            "series": self.metrics.series(),
            "rejected": self.rejected,
            "agents_rejected": self.agents_rejected,
        }
        if self.out_file:
            self.out_file.parent.mkdir(parents=True, exist_ok=True)
            self.out_file.write_text(json.dumps(summary, indent=2) + "\n")
        print(
            json.dumps(
                {"event": "metrics_done", "xi": summary["xi"], "theta": summary["theta"], "steps": summary["steps"]}
            ),
            flush=True,
        )


def main(args: list[str] | None = None) -> int:
    return spinning.run_finishing("bob-metrics", MetricsNode, args, lambda node: node.finish())


if __name__ == "__main__":
    sys.exit(main())
