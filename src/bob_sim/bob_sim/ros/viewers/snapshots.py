"""A node that watches a fleet's /swarm snapshots and turns them into frames (the markers node, the view).

Parameters: `scenario_file` (bob-fleet writes it; it gives the arena, rho and the fleet's size), or
else `arena` and `sensing_radius` by hand; `seconds_per_step`; `trail` (steps of target trail).
Subscriptions take the contract's snapshot QoS (RELIABLE, depth 1000), so a busy moment loses nothing.
"""

from geometry_msgs.msg import PoseArray
from rclpy.node import Node
from std_msgs.msg import UInt32MultiArray

from bob_interfaces import topics
from bob_interfaces.beacon import MessageError
from bob_interfaces.node_params import SCENARIO_FILE, SECONDS_PER_STEP
from bob_interfaces.params import Param
from bob_interfaces.ros import messages, qos
from bob_interfaces.ros.parameters import declare
from bob_interfaces.steps import StepClock
from bob_sim.scenario import load_scenario
from bob_sim.viewing.frames import Frame, FrameAssembler

PARAMETERS = {
    "scenario_file": SCENARIO_FILE,
    "arena": Param(30.0, "side L of the arena [-L/2, L/2]^2 (without scenario_file)", unit="model units", low=1e-6),
    "sensing_radius": Param(1.0, "sensing radius rho (without scenario_file)", unit="model units", low=0.0),
    "seconds_per_step": SECONDS_PER_STEP,
    "trail": Param(20, "steps of trail drawn behind each target", unit="steps", low=1, high=10_000),
}


class SnapshotViewer(Node):
    """Feeds /swarm/agents, /swarm/targets and /swarm/modes into a FrameAssembler; `on_frame` gets each frame."""

    def __init__(self, name: str, extra: dict | None = None) -> None:
        super().__init__(name)
        self.value = declare(self, {**PARAMETERS, **(extra or {})})
        self.arena, self.rho = self.value["arena"], self.value["sensing_radius"]
        if self.value["scenario_file"]:
            scenario = load_scenario(self.value["scenario_file"])
            self.arena, self.rho = scenario.world.arena, scenario.world.sensing_radius
        self.clock = StepClock(self.value["seconds_per_step"])
        self.frames = FrameAssembler(self.value["trail"])
        self.rejected: dict[str, int] = {}
        self.first_step = 0  # of the first part received
        profile = qos.SNAPSHOT_QOS
        self.create_subscription(PoseArray, topics.SWARM_AGENTS, lambda m: self._on_poses("agents", m), profile)
        self.create_subscription(PoseArray, topics.SWARM_TARGETS, lambda m: self._on_poses("targets", m), profile)
        self.create_subscription(UInt32MultiArray, topics.SWARM_MODES, self._on_modes, profile)

    def _on_poses(self, part: str, msg: PoseArray) -> None:
        try:
            step, points = messages.read_pose_array(msg, self.clock)
        except MessageError as error:
            return self._reject(error.reason)
        self._add(part, step, points)

    def _on_modes(self, msg: UInt32MultiArray) -> None:
        try:
            step, modes = messages.read_modes(msg)
        except MessageError as error:
            return self._reject(error.reason)
        self._add("modes", step, modes)

    def _add(self, part: str, step: int, values: list) -> None:
        self.first_step = self.first_step or step
        frame = self.frames.add(part, step, values)
        if frame is not None:
            self.on_frame(frame)

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def on_frame(self, frame: Frame) -> None:
        raise NotImplementedError
