"""One buoy's input handling, from plain values: validate every input, remember the newest valid beacon
of each fleet member, and step the strategy. The node (bob_agent.ros.node) takes the stamp (ns), frame
and numbers out of each message and hands them here; a simulation process that hosts many buoys hands
them the same values without messages, so both run this code.

Every input is checked before use and, if it fails, dropped and counted under a reason (`rejected`):
malformed or non-finite values, a frame other than topics.FRAME, positions outside the arena,
stamps in the future or older than `beacon_max_age` steps, senders outside the fleet. Distances are
metres on every topic (pose, detections, beacon and inbox rows, cmd_vel in m/s) and model units inside,
the scale being `metres_per_unit` (1.0 in simulation, where every conversion is exact). Time is the
step of ROS-time stamps only: in event mode the buoy's own pose stamps define the current step; in
timer mode (on a buoy) the node passes its ROS clock (sim time in simulation) with every input and to
`tick`: a stamp is judged against the clock when it arrives (after it: `future`), and each tick
perceives at the step of the clock with the newest pose that has arrived (its stamp at or before the
tick), so the timer's phase against the GPS never decides which fixes count. A pose older than
`pose_timeout_s` at a tick is a lost GPS: the agent does not step (the gate holds the buoy) and its
diagnostics say so; an inbox silent for `inbox_timeout_s` leaves it deciding alone, and it says so.
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from bob_agent import strategy
from bob_agent.buoy import Buoy
from bob_agent.inbox import check_inbox
from bob_agent.params import AgentParams
from bob_interfaces import readings, topics
from bob_interfaces.assembly import Rejections, StepAssembly
from bob_interfaces.beacon import FIELDS, BeaconRow, MessageError, scaled_row
from bob_interfaces.node_params import BUOY_ID, FLEET_SIZE, SECONDS_PER_STEP
from bob_interfaces.params import check_fields, field_of, param
from bob_interfaces.randomness import run_key
from bob_interfaces.steps import StepClock
from bob_interfaces.validation import ParameterError

Point = tuple[float, float]

# Relative slack of the arena bound, for positions that went through the metres_per_unit scale.
ARENA_SLACK = 1e-9


@dataclass(frozen=True)
class Rules:
    """What the agent accepts and how it steps, besides the strategy's parameters."""

    buoy_id: int = field_of(BUOY_ID)  # the node resolves -1 from its namespace before the rules are made
    fleet_size: int = field_of(FLEET_SIZE)
    arena: float = param(0.0, "side of the square arena centred on the origin; positions outside it are "
                         "rejected (0: no bound)", unit="model units", low=0.0)  # fmt: skip
    beacon_max_age: int = param(10, "steps a received beacon stays usable; older ones are rejected or forgotten",
                                unit="steps", low=0)  # fmt: skip
    metres_per_unit: float = param(1.0, "metres per model distance unit: the one scale between the "
                                   "model and the metres of every topic (pose, detections, beacon and inbox rows, "
                                   "cmd_vel)", unit="m", low=0.0, low_open=True)  # fmt: skip
    seconds_per_step: float = field_of(SECONDS_PER_STEP)
    pose_timeout_s: float = param(3.0, "timer mode: a newest pose older than this at a tick is a lost GPS: no "
                                  "step until a fresh one (the gate holds the buoy)", unit="s", low=0.0,
                                  low_open=True)  # fmt: skip
    inbox_timeout_s: float = param(5.0, "timer mode: an inbox silent for longer than this leaves the agent deciding "
                                   "alone (it says so on /diagnostics)", unit="s", low=0.0, low_open=True)  # fmt: skip
    timed: bool = False  # step on `tick` (rate > 0) instead of on each pose + detections pair

    def __post_init__(self) -> None:
        check_fields(self)
        if self.buoy_id < 0:
            raise ParameterError("buoy_id", self.buoy_id, "an index >= 0 (-1 only in a node in namespace bob_<i>)")
        if self.fleet_size and self.buoy_id >= self.fleet_size:
            raise ParameterError("buoy_id", self.buoy_id, f"an index below fleet_size={self.fleet_size}")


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
        k_max = rules.fleet_size - 1 if rules.fleet_size else 1_000_000
        self.buoy = Buoy(rules.buoy_id, params, run_key(seed), rules.beacon_max_age, k_max)
        self.clock = StepClock(rules.seconds_per_step)
        self.speed_scale = rules.metres_per_unit / rules.seconds_per_step
        self.half = rules.arena / 2.0 * (1.0 + ARENA_SLACK)
        self.rejected = Rejections()
        self.inputs = StepAssembly(("pose", "detections"), self.rejected)  # event mode
        self.now: int | None = None  # the latest step known (pose stamps, or the clock in timer mode)
        self.latest_pose: tuple[int, float, float] | None = None  # timer mode: stamp (ns), x, y
        self.first_tick: int | None = None  # timer mode: the clock (ns) of the first tick
        self.inbox_heard: int | None = None  # timer mode: the clock (ns) when the last inbox arrived
        self.pose_timeout_ns = round(rules.pose_timeout_s * 1e9)
        self.inbox_timeout_ns = round(rules.inbox_timeout_s * 1e9)
        self.fresh_detections: list[tuple[float, float]] | None = None  # timer mode: newest since the last step
        self.mode: int | None = None

    @property
    def state(self) -> strategy.AgentState | None:
        return self.buoy.state

    @property
    def perceived(self) -> int | None:
        return self.buoy.perceived

    @property
    def heard(self) -> dict[int, BeaconRow]:
        return self.buoy.heard

    @property
    def pending(self) -> dict[int, dict[str, object]]:
        return self.inputs.pending

    # ---- checks ----

    def reject(self, reason: str) -> None:
        self.rejected.reject(reason)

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

    def _timed_stamp_ok(self, kind: str, ns: int, clock_ns: int | None, older: bool) -> bool:
        """Timer mode: a stamp not after the clock when it arrives (the node always gives the clock), and not
        `older` than what is held."""
        if clock_ns is not None and ns > clock_ns:
            self.reject(f"{kind}_future")
            return False
        if older:
            self.reject(f"{kind}_stale")
            return False
        return True

    # ---- timer mode's state ----

    def pose_age_ns(self, clock_ns: int) -> int | None:
        """How old the newest pose is at `clock_ns` (None before any)."""
        return None if self.latest_pose is None else clock_ns - self.latest_pose[0]

    def gps_lost(self, clock_ns: int) -> bool:
        """Timer mode: no pose yet after the first tick, or the newest older than pose_timeout_s."""
        age = self.pose_age_ns(clock_ns)
        return (self.first_tick is not None) if age is None else age > self.pose_timeout_ns

    def inbox_age_ns(self, clock_ns: int) -> int | None:
        return None if self.inbox_heard is None else clock_ns - self.inbox_heard

    def alone(self, clock_ns: int) -> bool:
        """Timer mode: no inbox for longer than inbox_timeout_s (or none yet since the first tick)."""
        if not self.rules.timed or self.first_tick is None:
            return False
        since = self.first_tick if self.inbox_heard is None else self.inbox_heard
        return self.inbox_heard is None or clock_ns - since > self.inbox_timeout_ns

    # ---- inputs ----

    def on_pose(self, ns: int, frame: str, x: float, y: float, clock_ns: int | None = None) -> list[Output]:
        """The buoy's own position (metres in `frame`), stamped `ns` nanoseconds of ROS time; timer mode:
        `clock_ns` is the ROS clock when it arrived."""
        scale, exact = self.rules.metres_per_unit, not self.rules.timed
        got = self._read("pose", lambda: readings.position(ns, frame, x, y, self.clock, scale, exact))
        if got is None:
            return []
        step, x, y = got
        if problem := self._position_problem([(x, y)]):
            self.reject(f"pose_{problem}")
            return []
        if not self.rules.timed:
            return self._assemble(step, "pose", (x, y))
        older = self.latest_pose is not None and ns < self.latest_pose[0]
        if self._timed_stamp_ok("pose", ns, clock_ns, older):
            self.latest_pose = (ns, x, y)
        return []

    def on_detections(self, ns: int, frame: str, points: Sequence[Point], clock_ns: int | None = None) -> list[Output]:
        """The targets the buoy's sensors see (metres in `frame`), stamped `ns`; timer mode: `clock_ns` is the
        ROS clock when they arrived."""
        scale, exact = self.rules.metres_per_unit, not self.rules.timed
        got = self._read("detections", lambda: readings.positions(ns, frame, points, self.clock, scale, exact))
        if got is None:
            return []
        step, points = got
        if problem := self._position_problem(points):
            self.reject(f"detections_{problem}")
            return []
        if not self.rules.timed:
            return self._assemble(step, "detections", points)
        if self._timed_stamp_ok("detections", ns, clock_ns, self.perceived is not None and step < self.perceived):
            self.fresh_detections = points
        return []

    def _assemble(self, step: int, part: str, value: object) -> list[Output]:
        """Event mode: perceive once a step's pose and detections have both arrived."""
        out: list[Output] = []
        for done, got in self.inputs.add(step, part, value):
            self.now = max(done, self.now or 0)
            out.append(self._in_metres(self.buoy.perceive(done, *got["pose"], got["detections"])))
        return out

    def _in_metres(self, row: BeaconRow) -> BeaconRow:
        metres = self.rules.metres_per_unit
        return scaled_row(row, lambda v: v * metres)

    def on_inbox(self, data: Sequence[float], clock_ns: int | None = None) -> list[Output]:
        """Hear the inbox's usable rows (`data`: rows of FIELDS numbers, checked all at once by
        bob_agent.inbox), count the others, decide; timer mode: `clock_ns` is the ROS clock when it arrived
        (the radio is alive)."""
        if len(data) % FIELDS:
            self.reject("inbox_bad_shape")
            return []
        if self.rules.timed and clock_ns is not None:
            self.inbox_heard = clock_ns
        if self.now is None:
            self.reject("inbox_before_first_step")
            return []
        half = self.half if self.rules.arena else None
        usable, dropped = check_inbox(
            data, self.buoy_id, self.rules.fleet_size, half, self.now, self.rules.beacon_max_age,
            self.rules.metres_per_unit,
        )  # fmt: skip
        for reason, count in dropped.items():
            self.rejected[f"beacon_{reason}"] = self.rejected.get(f"beacon_{reason}", 0) + count
        self.buoy.hear(usable)
        return [] if self.rules.timed else self._decide()

    def tick(self, clock_ns: int) -> list[Output]:
        """Timer mode: perceive at the clock's step with the newest pose (unless it is older than
        pose_timeout_s: the GPS is lost) and any new detections, decide."""
        step = self.clock.step_at(clock_ns)
        self.now = step if self.now is None else max(self.now, step)
        if self.first_tick is None:
            self.first_tick = clock_ns
        if self.latest_pose is None or self.gps_lost(clock_ns):
            return []
        if self.perceived is not None and step <= self.perceived:
            return []
        _, x, y = self.latest_pose
        detections, self.fresh_detections = self.fresh_detections or [], None
        return [self._in_metres(self.buoy.perceive(step, x, y, detections)), *self._decide()]

    # ---- the step ----

    def _decide(self) -> list[Output]:
        """Decide the perceived step from the beacons held now. A second inbox in the same step decides it
        again from the perceived state, so the newest information wins and an early (or spoofed) inbox
        cannot leave the step without the command that the full inbox gives."""
        state = self.buoy.decide()
        if state is None:
            return []
        vx, vy = state.vx * self.speed_scale, state.vy * self.speed_scale
        if not (math.isfinite(vx) and math.isfinite(vy)):
            self.reject("command_non_finite")  # overflow from extreme inputs: hold still instead
            self.buoy.halt()
            vx = vy = 0.0
        out: list[Output] = [Command(self.perceived, vx, vy)]
        mode = topics.TRACK if self.buoy.state.tracking else topics.SEARCH
        if mode != self.mode:
            self.mode = mode
            out.append(ModeChange(mode))
        return out
