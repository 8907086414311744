"""The markers node: the fleet as RViz markers on /swarm/markers (visualization_msgs/MarkerArray).

    python -m bob_sim.ros.viewers.markers --ros-args -p scenario_file:=<run>/scenario.yaml
    rviz2 -d $(ros2 pkg prefix bob_bringup)/share/bob_bringup/rviz/fleet.rviz

Each array holds, in frame `map` and stamped with the step: the arena border (ns `arena`); each buoy
as an arrow along its heading (ns `buoys`, id = buoy index), coloured by mode (search blue, track
orange, dead grey), with its sensing disc of radius rho (ns `sensing`) and its id label (ns
`labels`); each target as a red sphere (ns `targets`, id = target index) with its trail of the last
`trail` steps (ns `trails`) and its label (ns `target_labels`). With `repulsion:=1`, each buoy's
repulsion radius R_i as a ring (ns `repulsion`), as its agent last reported it on /diagnostics (about
once a second: the ring lags the adaptive radius by up to that). Headings come from consecutive
snapshots (bob_sim.viewing.frames). At most `rate` arrays per second, the newest frame each time;
the topic is RELIABLE and TRANSIENT_LOCAL (depth 1), so an RViz started late gets the current one.
"""

import math
import re
import sys
from collections.abc import Mapping

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point, Pose
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from bob_interfaces import topics
from bob_interfaces.params import Param
from bob_interfaces.ros import diagnostics, messages, qos, spinning
from bob_sim.ros.viewers.snapshots import SnapshotViewer
from bob_sim.viewing.frames import Frame

TOPIC = topics.SWARM_MARKERS
QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)  # fmt: skip
MODE_COLOURS = {topics.SEARCH: (0.12, 0.47, 0.71), topics.TRACK: (1.0, 0.50, 0.05)}
DEAD_COLOUR = (0.55, 0.55, 0.55)
TARGET_COLOUR = (0.84, 0.15, 0.16)
BORDER_COLOUR = (0.2, 0.2, 0.2)
RING_POINTS = 48
BUOY_HARDWARE_ID = re.compile(r"bob_(\d+)")  # an agent status's hardware_id: its namespace's last part


def colour(rgb: tuple[float, float, float], alpha: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)


def mode_colour(mode: int) -> tuple[float, float, float]:
    return MODE_COLOURS.get(mode, DEAD_COLOUR)


def pose(x: float, y: float, z: float = 0.0, heading: float = 0.0) -> Pose:
    """A pose at (x, y, z) turned by `heading` radians about z."""
    return Pose(position=Point(x=float(x), y=float(y), z=z), orientation=messages.yaw_quaternion(heading))


class MarkerBuilder:
    """Builds the MarkerArray of a frame; sizes scale with the arena so any arena looks alike."""

    def __init__(self, arena: float, rho: float) -> None:
        self.arena, self.rho = arena, rho
        self.size = arena / 50.0  # a buoy's arrow length

    def build(self, frame: Frame, stamp, radii: Mapping[int, float] | None = None) -> MarkerArray:
        """The frame's markers; `radii`: buoy index -> repulsion radius, drawn as rings (none if None)."""
        self.stamp = stamp
        markers = [self._border()]
        for i, ((x, y), mode, heading) in enumerate(zip(frame.agents, frame.modes, frame.agent_headings, strict=False)):
            rgb = mode_colour(mode)
            arrow = self._marker("buoys", i, Marker.ARROW, pose(x, y, 0.05, heading), colour(rgb))
            arrow.scale.x, arrow.scale.y, arrow.scale.z = self.size, self.size * 0.5, self.size * 0.5
            disc = self._marker("sensing", i, Marker.CYLINDER, pose(x, y), colour(rgb, 0.15))
            disc.scale.x = disc.scale.y = 2.0 * self.rho
            disc.scale.z = 0.01
            markers += [arrow, disc, self._label("labels", i, f"bob_{i}", x, y)]
            if radii is not None and i in radii:
                markers.append(self._ring(i, x, y, radii[i], rgb))
        for m, ((x, y), heading, trail) in enumerate(
            zip(frame.targets, frame.target_headings, frame.trails, strict=False)
        ):
            sphere = self._marker("targets", m, Marker.SPHERE, pose(x, y, 0.05, heading), colour(TARGET_COLOUR))
            sphere.scale.x = sphere.scale.y = sphere.scale.z = self.size
            line = self._marker("trails", m, Marker.LINE_STRIP, pose(0.0, 0.0), colour(TARGET_COLOUR, 0.6))
            line.scale.x = self.size * 0.15
            line.points = [Point(x=float(px), y=float(py), z=0.02) for px, py in trail]
            markers += [sphere, line, self._label("target_labels", m, f"target_{m}", x, y)]
        return MarkerArray(markers=markers)

    def _marker(self, ns: str, index: int, kind: int, where: Pose, rgba: ColorRGBA) -> Marker:
        marker = Marker(ns=ns, id=index, type=kind, action=Marker.ADD, pose=where, color=rgba)
        marker.header.frame_id = topics.FRAME
        marker.header.stamp = self.stamp
        return marker

    def _label(self, ns: str, index: int, text: str, x: float, y: float) -> Marker:
        label = self._marker(ns, index, Marker.TEXT_VIEW_FACING, pose(x, y + self.size, 0.3), colour(BORDER_COLOUR))
        label.scale.z = self.size * 0.8
        label.text = text
        return label

    def _ring(self, index: int, x: float, y: float, radius: float, rgb: tuple[float, float, float]) -> Marker:
        ring = self._marker("repulsion", index, Marker.LINE_STRIP, pose(x, y), colour(rgb, 0.8))
        ring.scale.x = self.size * 0.08
        turns = (2.0 * math.pi * j / RING_POINTS for j in range(RING_POINTS + 1))
        ring.points = [Point(x=radius * math.cos(a), y=radius * math.sin(a), z=0.01) for a in turns]
        return ring

    def _border(self) -> Marker:
        half = self.arena / 2.0
        border = self._marker("arena", 0, Marker.LINE_STRIP, pose(0.0, 0.0), colour(BORDER_COLOUR))
        border.scale.x = self.size * 0.1
        corners = [(-half, -half), (half, -half), (half, half), (-half, half), (-half, -half)]
        border.points = [Point(x=x, y=y, z=0.0) for x, y in corners]
        return border


def repulsion_radii(msg: DiagnosticArray) -> dict[int, float]:
    """Buoy index -> repulsion radius, from the agents' statuses in `msg` that carry a finite, non-negative
    one (the world's statuses, an agent before its first step and malformed values are skipped)."""
    radii = {}
    for status in msg.status:
        buoy = BUOY_HARDWARE_ID.fullmatch(status.hardware_id)
        value = next((kv.value for kv in status.values if kv.key == diagnostics.REPULSION_RADIUS), None)
        try:
            radius = float(value)
        except (TypeError, ValueError):
            continue
        if buoy and math.isfinite(radius) and radius >= 0.0:
            radii[int(buoy.group(1))] = radius
    return radii


class MarkersNode(SnapshotViewer):
    def __init__(self) -> None:
        super().__init__(
            "markers",
            {
                "rate": Param(10.0, "largest number of marker arrays a second", unit="Hz", low=0.01, high=1000.0),
                "repulsion": Param(0, "1: also draw each buoy's repulsion radius (from /diagnostics)", low=0, high=1),
            },
        )
        self.builder = MarkerBuilder(self.arena, self.rho)
        self.radii: dict[int, float] | None = None
        if self.value["repulsion"]:
            self.radii = {}
            self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_diagnostics, qos.DIAGNOSTICS_QOS)
        self.publisher = self.create_publisher(MarkerArray, TOPIC, QOS)
        self.newest: Frame | None = None
        self.create_timer(1.0 / self.value["rate"], self.on_timer)

    def on_frame(self, frame: Frame) -> None:
        self.newest = frame

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        self.radii.update(repulsion_radii(msg))

    def on_timer(self) -> None:
        if self.newest is not None:
            stamp = messages.step_stamp(self.clock, self.newest.step)
            self.publisher.publish(self.builder.build(self.newest, stamp, self.radii))
            self.newest = None


def main(args: list[str] | None = None) -> int:
    return spinning.run("bob-markers", lambda: [MarkersNode()], args)


if __name__ == "__main__":
    sys.exit(main())
