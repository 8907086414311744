"""One buoy's message handling without rclpy: validate every input, remember the newest valid beacon
of each fleet member, and step the strategy; the node only wires topics and clocks to it.

Every input is checked before use and, if it fails, dropped and counted under a reason (`rejected`):
malformed or non-finite values, a frame other than topics.FRAME, positions outside the arena,
stamps in the future or older than `beacon_max_age` steps, senders outside the fleet. Time is the
step of ROS-time stamps only: in event mode the buoy's own pose stamps define the current step; in
timer mode the node passes the step of its ROS clock (sim time in simulation) to `tick`.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

from geometry_msgs.msg import PoseArray, PoseStamped
from std_msgs.msg import Float64MultiArray

from bob_agent import strategy
from bob_agent.params import AgentParams
from bob_interfaces import topics
from bob_interfaces.messages import (
    BeaconRow,
    MessageError,
    StepClock,
    read_beacon_rows_each,
    read_pose,
    read_pose_array,
)
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_interfaces.validation import ParameterError, check_float, check_int

# Poses and detections held for steps not perceived yet; more would only be a flood of bad stamps.
MAX_PENDING_STEPS = 16
# Relative slack of the arena bound, for positions that went through the metres_per_unit scale.
ARENA_SLACK = 1e-9


@dataclass(frozen=True)
class Rules:
    """What the agent accepts and how it steps, besides the strategy's parameters."""

    buoy_id: int
    fleet_size: int = 0  # beacons from ids 0 .. fleet_size - 1 are used (0: any id)
    arena: float = 0.0  # side of the square arena centred on the origin, model units (0: no bound)
    beacon_max_age: int = 10  # steps a received beacon stays usable
    metres_per_unit: float = 1.0
    seconds_per_step: float = 1.0
    timed: bool = False  # step on `tick` (rate > 0) instead of on each pose + detections pair

    def __post_init__(self) -> None:
        check_int("buoy_id", self.buoy_id, 0)
        check_int("fleet_size", self.fleet_size, 0)
        if self.fleet_size and self.buoy_id >= self.fleet_size:
            raise ParameterError("buoy_id", self.buoy_id, f"an index below fleet_size={self.fleet_size}")
        check_float("arena", self.arena, 0.0)
        check_int("beacon_max_age", self.beacon_max_age, 0)
        check_float("metres_per_unit", self.metres_per_unit, 0.0, low_open=True)
        check_float("seconds_per_step", self.seconds_per_step, 1e-9)  # stamps are whole nanoseconds


@dataclass(frozen=True)
class Command:
    """A velocity command for `step`, in m/s (model units per step x metres_per_unit / seconds_per_step)."""

    step: int
    vx: float
    vy: float


@dataclass(frozen=True)
class ModeChange:
    mode: int  # topics.SEARCH or topics.TRACK


Output = BeaconRow | Command | ModeChange


class AgentCore:
    """Inputs in (ROS messages), outputs out (beacon rows, commands, mode changes); never raises on input."""

    def __init__(self, params: AgentParams, rules: Rules, seed: int) -> None:
        self.params, self.rules = params, rules
        self.buoy_id = rules.buoy_id
        self.draws = run_key(seed), stream_id(StreamKind.AGENT, rules.buoy_id)
        self.clock = StepClock(rules.seconds_per_step)
        self.speed_scale = rules.metres_per_unit / rules.seconds_per_step
        self.half = rules.arena / 2.0 * (1.0 + ARENA_SLACK)
        self.state: strategy.AgentState | None = None
        self.perceived: int | None = None  # the step of the last perception
        self.perceived_state: strategy.AgentState | None = None  # the state right after that perception
        self.now: int | None = None  # the latest step known (pose stamps, or the clock in timer mode)
        self.pending: dict[int, dict[str, object]] = {}  # event mode: step -> pose / detections
        self.latest_pose: tuple[int, float, float] | None = None  # timer mode
        self.fresh_detections: list[tuple[float, float]] | None = None  # timer mode: newest since the last step
        self.heard: dict[int, BeaconRow] = {}  # sender -> newest valid beacon row
        self.mode: int | None = None
        self.rejected: dict[str, int] = {}

    # ---- checks ----

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def inside(self, x: float, y: float) -> bool:
        return not self.rules.arena or (abs(x) <= self.half and abs(y) <= self.half)

    def _position_problem(self, points: list[tuple[float, float]]) -> str | None:
        """Why positions in model units cannot be used (a finite value can overflow through the scale)."""
        if not all(math.isfinite(x) and math.isfinite(y) for x, y in points):
            return "non_finite"
        if not all(self.inside(x, y) for x, y in points):
            return "outside_arena"
        return None

    def _read(self, kind: str, read: Callable[[], tuple]) -> tuple | None:
        try:
            return read()
        except MessageError as error:
            self.reject(f"{kind}_{error.reason}")
            return None

    def _stamp_ok(self, kind: str, step: int, newest: int | None) -> bool:
        """Event mode: a step not perceived yet. Timer mode: not after the clock, not before `newest`."""
        if self.rules.timed:
            if self.now is not None and step > self.now:
                self.reject(f"{kind}_future")
                return False
            stale = newest is not None and step < newest
        else:
            stale = self.perceived is not None and step <= self.perceived
        if stale:
            self.reject(f"{kind}_stale")
        return not stale

    # ---- inputs ----

    def on_pose(self, msg: PoseStamped) -> list[Output]:
        got = self._read("pose", lambda: read_pose(msg, self.clock, self.rules.metres_per_unit, not self.rules.timed))
        if got is None:
            return []
        step, x, y = got
        if problem := self._position_problem([(x, y)]):
            self.reject(f"pose_{problem}")
            return []
        if not self._stamp_ok("pose", step, self.latest_pose[0] if self.latest_pose else None):
            return []
        if self.rules.timed:
            self.latest_pose = (step, x, y)
            return []
        return self._hold(step, "pose", (x, y))

    def on_detections(self, msg: PoseArray) -> list[Output]:
        got = self._read(
            "detections", lambda: read_pose_array(msg, self.clock, self.rules.metres_per_unit, not self.rules.timed)
        )
        if got is None:
            return []
        step, points = got
        if problem := self._position_problem(points):
            self.reject(f"detections_{problem}")
            return []
        if not self._stamp_ok("detections", step, self.perceived):
            return []
        if self.rules.timed:
            self.fresh_detections = points
            return []
        return self._hold(step, "detections", points)

    def _hold(self, step: int, kind: str, value: object) -> list[Output]:
        """Event mode: keep a pose or detections until its partner of the same step arrives, then perceive."""
        if step not in self.pending and len(self.pending) >= MAX_PENDING_STEPS:
            self.reject(f"{kind}_backlog")
            return []
        got = self.pending.setdefault(step, {})
        got[kind] = value
        if "pose" not in got or "detections" not in got:
            return []
        self.now = max(step, self.now or 0)
        return self._perceive(step, *got["pose"], got["detections"])

    def on_inbox(self, msg: Float64MultiArray) -> list[Output]:
        try:
            rows = read_beacon_rows_each(msg)
        except MessageError as error:
            self.reject(f"inbox_{error.reason}")
            return []
        if self.now is None:
            self.reject("inbox_before_first_step")
            return []
        for row in rows:
            reason = row.reason if isinstance(row, MessageError) else self._row_problem(row)
            if reason:
                self.reject(f"beacon_{reason}")
            elif row.sender not in self.heard or row.step > self.heard[row.sender].step:
                self.heard[row.sender] = row
        return [] if self.rules.timed else self._decide()

    def _row_problem(self, row: BeaconRow) -> str | None:
        if row.sender == self.buoy_id:
            return "own_id"
        if self.rules.fleet_size and row.sender >= self.rules.fleet_size:
            return "unknown_sender"
        if not self.inside(row.x, row.y) or (row.sighting and not self.inside(*row.sighting[:2])):
            return "outside_arena"
        if row.step > self.now:
            return "future"
        if row.sighting and row.sighting[2] > row.step:
            return "sighting_after_stamp"
        if self.now - row.step > self.rules.beacon_max_age:
            return "stale"
        return None

    def tick(self, clock_ns: int) -> list[Output]:
        """Timer mode: perceive at the clock's step with the latest pose and any new detections, decide."""
        step = self.clock.step_at(clock_ns)
        self.now = step if self.now is None else max(self.now, step)
        if self.latest_pose is None or (self.perceived is not None and step <= self.perceived):
            return []
        _, x, y = self.latest_pose
        detections, self.fresh_detections = self.fresh_detections or [], None
        return self._perceive(step, x, y, detections) + self._decide()

    # ---- the step ----

    def _perceive(self, step: int, x: float, y: float, detections: list[tuple[float, float]]) -> list[Output]:
        if self.state is None:
            self.state = strategy.initial_state(x, y, self.params)
        else:
            self.state = replace(self.state, x=x, y=y)
        recorded = self.state.tracking
        self.state = strategy.perceive(self.state, detections, step, self.params)
        self.perceived, self.perceived_state = step, self.state
        self.pending = {s: v for s, v in self.pending.items() if s > step}
        seen = self.state.sighting
        return [BeaconRow(self.buoy_id, step, x, y, (seen.x, seen.y, seen.time) if seen else None, recorded)]

    def usable_beacons(self, step: int) -> list[strategy.Beacon]:
        """The newest beacon of each sender that is at most beacon_max_age old at `step` (older ones are
        forgotten); a sighting older than t_mem is left out, as its sender would have forgotten it."""
        max_age, t_mem = self.rules.beacon_max_age, self.params.t_mem
        self.heard = {s: r for s, r in self.heard.items() if step - r.step <= max_age}
        beacons = []
        for r in self.heard.values():
            if r.step <= step:
                seen = r.sighting is not None and step - r.sighting[2] <= t_mem
                beacons.append(strategy.Beacon(r.sender, r.x, r.y, strategy.Sighting(*r.sighting) if seen else None))
        return beacons

    def _decide(self) -> list[Output]:
        """Decide the perceived step from the beacons held now. A second inbox in the same step decides it
        again from the perceived state, so the newest information wins and an early (or spoofed) inbox
        cannot leave the step without the command that the full inbox gives."""
        if self.perceived_state is None:
            return []
        step, perceived = self.perceived, self.perceived_state
        neighbours = strategy.nearest_neighbours(perceived, self.usable_beacons(step), self.params.k)
        key, stream = self.draws
        self.state = strategy.decide(perceived, neighbours, self.params, lambda: uniform(key, stream, step, 0))
        vx, vy = self.state.vx * self.speed_scale, self.state.vy * self.speed_scale
        if not (math.isfinite(vx) and math.isfinite(vy)):
            self.reject("command_non_finite")  # overflow from extreme inputs: hold still instead
            self.state = replace(self.state, vx=0.0, vy=0.0)
            vx = vy = 0.0
        out: list[Output] = [Command(step, vx, vy)]
        mode = topics.TRACK if self.state.tracking else topics.SEARCH
        if mode != self.mode:
            self.mode = mode
            out.append(ModeChange(mode))
        return out
