"""One target's message handling without rclpy: validate each input, assemble a step's pose, contacts
and others, and step the target; the node only wires topics to it. Never raises on input: a bad
message is dropped and counted under a reason (`rejected`)."""

from dataclasses import dataclass

from geometry_msgs.msg import PoseArray, PoseStamped

from bob_interfaces import messages
from bob_interfaces.assembly import Rejections, StepAssembly
from bob_interfaces.params import check_fields, param
from bob_interfaces.randomness import run_key
from bob_target.params import TargetParams
from bob_target.target import Target

PARTS = ("pose", "contacts", "others")


@dataclass(frozen=True)
class TargetSetup:
    """Who the target is and the frame it lives in, besides its policy's parameters."""

    target_id: int = param(0, "this target's index", low=0)
    seed: int = param(0, "run seed of this target's random stream", low=0, high=2**63 - 1)
    arena: float = param(30.0, "arena side length L", unit="model units", low=0.0, low_open=True)
    seconds_per_step: float = param(1.0, "seconds of ROS time per model step", unit="s", low=1e-9)

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Command:
    step: int
    vx: float
    vy: float


class TargetCore:
    """Messages in, one velocity command per completed step out."""

    def __init__(self, params: TargetParams, setup: TargetSetup) -> None:
        self.target = Target(setup.target_id, params, run_key(setup.seed), setup.arena)
        self.clock = messages.StepClock(setup.seconds_per_step)
        self.rejected = Rejections()
        self.inputs = StepAssembly(PARTS, self.rejected)

    @property
    def done_step(self) -> int:
        return self.inputs.released

    def on_pose(self, msg: PoseStamped) -> list[Command]:
        try:
            step, x, y = messages.read_pose(msg, self.clock)
        except messages.MessageError as error:
            self.rejected.reject("pose_" + error.reason)
            return []
        return self._assemble(step, "pose", (x, y))

    def on_points(self, part: str, msg: PoseArray) -> list[Command]:
        """`contacts` or `others`: a stamped array of positions."""
        try:
            step, points = messages.read_pose_array(msg, self.clock)
        except messages.MessageError as error:
            self.rejected.reject(f"{part}_{error.reason}")
            return []
        return self._assemble(step, part, points)

    def _assemble(self, step: int, part: str, value: object) -> list[Command]:
        out = []
        for done, got in self.inputs.add(step, part, value):
            state = self.target.step(done, got["pose"], got["contacts"], got["others"])
            out.append(Command(done, state.vx, state.vy))
        return out
