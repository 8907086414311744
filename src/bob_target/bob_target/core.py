"""One target's input handling, from plain values: validate each input, assemble a step's pose, contacts
and others, and step the target; the node (bob_target.ros.node) takes the stamp (ns), frame and numbers
out of each message. Never raises on input: a bad input is dropped and counted under a reason (`rejected`)."""

from collections.abc import Sequence
from dataclasses import dataclass

from bob_interfaces import readings
from bob_interfaces.assembly import Rejections, StepAssembly
from bob_interfaces.beacon import MessageError
from bob_interfaces.node_params import SECONDS_PER_STEP, SEED
from bob_interfaces.params import check_fields, field_of, param
from bob_interfaces.randomness import run_key
from bob_interfaces.steps import StepClock
from bob_target.params import TargetParams
from bob_target.target import Target

PARTS = ("pose", "contacts", "others")


@dataclass(frozen=True)
class TargetSetup:
    """Who the target is and the frame it lives in, besides its policy's parameters."""

    target_id: int = param(0, "this target's index", low=0)
    seed: int = field_of(SEED)
    arena: float = param(30.0, "arena side length L", unit="model units", low=0.0, low_open=True)
    seconds_per_step: float = field_of(SECONDS_PER_STEP)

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
        self.clock = StepClock(setup.seconds_per_step)
        self.rejected = Rejections()
        self.inputs = StepAssembly(PARTS, self.rejected)

    @property
    def done_step(self) -> int:
        return self.inputs.released

    def on_pose(self, ns: int, frame: str, x: float, y: float) -> list[Command]:
        try:
            step, x, y = readings.position(ns, frame, x, y, self.clock)
        except MessageError as error:
            self.rejected.reject("pose_" + error.reason)
            return []
        return self._assemble(step, "pose", (x, y))

    def on_points(self, part: str, ns: int, frame: str, points: Sequence[tuple[float, float]]) -> list[Command]:
        """`contacts` or `others`: stamped positions."""
        try:
            step, points = readings.positions(ns, frame, points, self.clock)
        except MessageError as error:
            self.rejected.reject(f"{part}_{error.reason}")
            return []
        return self._assemble(step, part, points)

    def _assemble(self, step: int, part: str, value: object) -> list[Command]:
        out = []
        for done, got in self.inputs.add(step, part, value):
            state = self.target.step(done, got["pose"], got["contacts"], got["others"])
            out.append(Command(done, state.vx, state.vy))
        return out
