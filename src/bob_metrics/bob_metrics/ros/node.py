"""The metrics node: Xi and Theta of a running fleet, from the world's snapshots and the buoys' modes.

Step t is recorded once the snapshot of its start (/swarm/agents, /swarm/targets) and the modes the
buoys recorded at it (/swarm/modes, relayed from their beacons) have all arrived; a dead buoy
(mode 255) neither covers nor counts. Running values go to /metrics/xi and /metrics/theta, progress
to stdout as JSON lines, and a summary to `out_file` when the run ends.

With `value_reader` (bob-fleet --record: the recorder), the values are held until that node's
subscriptions have been matched by this node's publishers, then sent in order: the topics are VOLATILE,
so a value sent before the match would be lost to it, although it already sees the publishers.
"""

import json
import sys
import time
from pathlib import Path

from geometry_msgs.msg import PoseArray
from rclpy.node import Node
from std_msgs.msg import Float64, String, UInt32MultiArray

from bob_interfaces import topics
from bob_interfaces.assembly import Rejections, StepAssembly
from bob_interfaces.beacon import MessageError
from bob_interfaces.events import Event, emit
from bob_interfaces.params import params_of
from bob_interfaces.ros import messages, qos, spinning
from bob_interfaces.ros.parameters import declare
from bob_interfaces.steps import StepClock
from bob_metrics.metrics import TrackingMetrics, coverage
from bob_metrics.settings import MetricsSettings

PARAMETERS = params_of(MetricsSettings)
MATCH_POLL_S = 0.02  # how often held values check whether `value_reader` has been matched
PARTS = ("agents", "targets", "modes")


class MetricsNode(Node):
    def __init__(self) -> None:
        super().__init__("metrics")
        value = declare(self, PARAMETERS)
        self.radius, self.steps = value["sensing_radius"], value["steps"]
        self.out_file = Path(value["out_file"]) if value["out_file"] else None
        self.progress_every = value["progress_every"]
        self.step_clock = StepClock(value["seconds_per_step"])
        self.metrics = TrackingMetrics(value["targets"], value["window"])
        self.rejected = Rejections()
        # Steps are recorded in order; a step whose parts never all arrive holds the series (at most a
        # run's worth of later steps wait, then they count as a backlog).
        self.inputs = StepAssembly(PARTS, self.rejected, max_pending=self.steps, in_order=True)
        self.last_progress = 0.0
        self.summarised = False
        self.last = 0
        profile = qos.SNAPSHOT_QOS
        self.xi_pub = self.create_publisher(Float64, topics.METRICS_XI, profile)
        self.theta_pub = self.create_publisher(Float64, topics.METRICS_THETA, profile)
        self.value_reader = value["value_reader"]
        self.held: list[tuple[float, float]] = []  # (xi, theta) of each step not yet sent, in order
        self.match_poll = self.create_timer(MATCH_POLL_S, self.send_held) if self.value_reader else None
        self.create_subscription(PoseArray, topics.SWARM_AGENTS, lambda m: self.on_snapshot("agents", m), profile)
        self.create_subscription(PoseArray, topics.SWARM_TARGETS, lambda m: self.on_snapshot("targets", m), profile)
        self.create_subscription(UInt32MultiArray, topics.SWARM_MODES, self.on_modes, profile)
        self.node_rejected: dict[str, dict[str, dict[str, int]]] = {"agents": {}, "targets": {}}
        # relative names (bob_<i>/rejected): under this node's namespace, the fleet's (bob-fleet --namespace)
        names = {"agents": map(topics.buoy_name, range(value["agents"])),
                 "targets": map(topics.target_name, range(value["targets"]))}  # fmt: skip
        for group, nodes in names.items():
            for name in nodes:
                on_counts = lambda m, g=group, n=name: self.on_node_rejected(g, n, m)  # noqa: E731
                self.create_subscription(String, f"{name}/{topics.REJECTED}", on_counts, qos.LATCHED_QOS)

    def on_snapshot(self, name: str, msg: PoseArray) -> None:
        try:
            step, points = messages.read_pose_array(msg, self.step_clock)
        except MessageError as error:
            self.rejected.reject(error.reason)
            return
        self.store(step, name, points)

    def on_node_rejected(self, group: str, name: str, msg: String) -> None:
        """A buoy's or target's latest counts of the inputs it rejected, {reason: count} as JSON."""
        try:
            counts = json.loads(msg.data)
            if not isinstance(counts, dict) or not all(isinstance(v, int) for v in counts.values()):
                raise ValueError("not a {reason: count} object")
        except ValueError:
            self.rejected.reject("counts_malformed")
            return
        self.node_rejected[group][name] = {str(k): v for k, v in counts.items()}

    def on_modes(self, msg: UInt32MultiArray) -> None:
        try:
            step, modes = messages.read_modes(msg)
        except MessageError as error:
            self.rejected.reject(error.reason)
            return
        self.store(step, "modes", modes)

    def store(self, step: int, name: str, value: object) -> None:
        for done, got in self.inputs.add(step, name, value):
            self.record(done, got["agents"], got["targets"], got["modes"])

    def record(self, step: int, agents: list, targets: list, modes: list[int]) -> None:
        self.last = step
        live = [p for p, mode in zip(agents, modes, strict=False) if mode != topics.DEAD]
        covered = coverage(live, targets, self.radius)
        self.metrics.record(covered, [mode == topics.TRACK for mode in modes if mode != topics.DEAD])
        self.held.append((self.metrics.xi, self.metrics.theta))
        self.send_held()
        now = time.monotonic()
        if now - self.last_progress >= self.progress_every or self.last == self.steps:
            self.last_progress = now
            emit(Event.METRICS, step=self.last, xi=self.metrics.xi, theta=self.metrics.theta)
        if self.last == self.steps:
            self.finish()

    def send_held(self) -> None:
        """Publish the held values, once `value_reader` (if any) has been matched by both publishers."""
        if self.match_poll is not None:
            if not all(spinning.matched_by(self, pub, self.value_reader) for pub in (self.xi_pub, self.theta_pub)):
                return
            self.match_poll.cancel()
            self.match_poll = None
        for xi, theta in self.held:
            self.xi_pub.publish(Float64(data=xi))
            self.theta_pub.publish(Float64(data=theta))
        sent_last = bool(self.held) and self.last == self.steps
        self.held.clear()
        if sent_last:
            spinning.wait_for_acks((self.xi_pub, self.theta_pub), 1.0)  # e.g. bob-fleet --record's recorder

    @property
    def finished(self) -> bool:
        """The summary is written and every value sent: the process may end."""
        return self.summarised and not self.held

    def finish(self) -> None:
        if self.summarised:
            return
        self.summarised = True
        summary = {
            "xi": self.metrics.xi,
            "theta": self.metrics.theta,
            "steps": self.metrics.total.steps,
            "complete": self.metrics.total.steps == self.steps,
            "series": self.metrics.series(),
            "rejected": self.rejected,
            "agents_rejected": self.node_rejected["agents"],
            "targets_rejected": self.node_rejected["targets"],
        }
        if self.out_file:
            self.out_file.parent.mkdir(parents=True, exist_ok=True)
            self.out_file.write_text(json.dumps(summary, indent=2) + "\n")
        emit(Event.METRICS_DONE, xi=summary["xi"], theta=summary["theta"], steps=summary["steps"])


def main(args: list[str] | None = None) -> int:
    return spinning.run_finishing("bob-metrics", MetricsNode, args, lambda node: node.finish())


if __name__ == "__main__":
    sys.exit(main())
