"""The live browser view of a running fleet: `bob-fleet --view [PORT]` starts this node.

    python -m bob_sim.ros.viewers.view --ros-args -p scenario_file:=<run>/scenario.yaml -p port:=8765

It watches /swarm/agents, /swarm/targets, /swarm/modes, /metrics/xi and /metrics/theta and serves
the page of bob_sim.viewing on http://127.0.0.1:PORT/ (port 0: a free one), updated live over
server-sent events. Once serving it reports the VIEW event (bob_interfaces.events) with its URL.

Xi and Theta are unstamped (std_msgs/Float64): the k-th value is step k when the view was there
from step 1; a view that joined later takes the first value it gets for the newest complete frame's
step (the metrics node computes step t from the same snapshots, so its value follows that frame).
"""

import os
import sys
from collections import deque

from std_msgs.msg import Float64

from bob_interfaces import topics
from bob_interfaces.events import Event, emit
from bob_interfaces.params import Param
from bob_interfaces.ros import qos, spinning
from bob_interfaces.validation import ParameterError
from bob_sim.ros.viewers.snapshots import SnapshotViewer
from bob_sim.viewing.frames import Frame
from bob_sim.viewing.server import Feed, ViewServer


class ViewNode(SnapshotViewer):
    def __init__(self) -> None:
        extra = {
            "port": Param(0, "TCP port on 127.0.0.1 (0: a free one)", low=0, high=65535),
            "fps": Param(20.0, "largest number of page updates a second", unit="Hz", low=0.1, high=100.0),
        }
        super().__init__("view", extra)
        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        namespace = self.get_namespace()  # the fleet's: two fleets may share a domain
        title = f"live, ROS domain {domain}" + (f", namespace {namespace}" if namespace != "/" else "")
        info = {"arena": self.arena, "sensing_radius": self.rho, "source": "live", "title": title}
        self.feed = Feed(info)
        self.pending: dict[str, deque[float]] = {topics.METRICS_XI: deque(), topics.METRICS_THETA: deque()}
        self.metric_step: int | None = None  # the step of the last (Xi, Theta) pair
        for name in self.pending:
            self.create_subscription(Float64, name, lambda m, n=name: self.on_metric(n, m), qos.SNAPSHOT_QOS)
        try:
            self.server = ViewServer(self.feed, self.value["port"], self.value["fps"]).start()
        except OSError as error:
            allowed = f"a free TCP port on 127.0.0.1 ({error.strerror})"
            raise ParameterError("port", self.value["port"], allowed) from None
        emit(Event.VIEW, url=self.server.url)

    def on_frame(self, frame: Frame) -> None:
        self.feed.put_frame(frame.as_dict())

    def on_metric(self, name: str, msg: Float64) -> None:
        """Pair the k-th Xi with the k-th Theta, numbered from step 1 (or, joined late, the newest frame's)."""
        if self.metric_step is None:
            if self.first_step == 1:
                self.metric_step = 0
            elif self.frames.last is not None:
                self.metric_step = self.frames.last.step - 1
            else:  # joined late, no frame yet: the step of the first snapshot part is the best guess
                self.metric_step = max(self.first_step - 1, 0)
        self.pending[name].append(msg.data)
        xis, thetas = self.pending[topics.METRICS_XI], self.pending[topics.METRICS_THETA]
        while xis and thetas:
            self.metric_step += 1
            self.feed.put_metrics(self.metric_step, xis.popleft(), thetas.popleft())

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-view", lambda: [ViewNode()], args)


if __name__ == "__main__":
    sys.exit(main())
