"""The safety gate between the agent and the drive (as twist_mux is for ground robots): it passes the
agent's map-frame velocity on, or overrides it. The rules, highest priority first:

- `emergency_stop`: engaged by the estop service, a zero command until released;
- `operator_hold`: engaged by the hold service, a zero command until released;
- `pose_stale`: no pose yet, or the newest is older than `pose_timeout_s`: a zero command (the buoy
  does not drive blind) until a fresh pose arrives;
- `geofence`: the buoy is outside the geofence: it steers back inside at `return_speed`, ignoring the
  agent, until it is `geofence_margin_m` within it;
- `return_to_point`: engaged by the return service: station keeping at the return point, a PI
  controller (so a steady drift is cancelled, not only slowed), ignoring the agent;
- `agent`: the agent's command, unchanged.

Plain values only (stamps in ns, map metres, m/s); the node wires topics, services and the clock.
"""

import math
from dataclasses import dataclass

from bob_buoy.geofence import Geofence, nearest_on_segment, signed_area
from bob_interfaces.params import Param, check_fields, param

NS_PER_S = 1_000_000_000
RULES = ("emergency_stop", "operator_hold", "pose_stale", "geofence", "return_to_point", "agent")
TINY = 1e-9  # m: a buoy this close to the border has no direction to it
RATE = Param(2.0, "while a rule overrides the agent, the gate sends its command this often (ROS time; 0: only "
             "in answer to the agent's commands, as a lockstep simulation wants)", unit="Hz", low=0.0, high=100.0)


@dataclass(frozen=True)
class GateRules:
    pose_timeout_s: float = param(3.0, "a pose older than this (or none yet) holds the buoy: the GPS is lost",
                                  unit="s", low=0.0, low_open=True)  # fmt: skip
    geofence_margin_m: float = param(5.0, "outside the geofence the buoy steers back until it is this far inside",
                                     unit="m", low=0.0)  # fmt: skip
    return_speed: float = param(1.0, "speed of the geofence's return and the largest speed of station keeping",
                                unit="m/s", low=0.0, low_open=True)  # fmt: skip
    station_gain: float = param(0.2, "station keeping: velocity per metre off the return point (proportional)",
                                unit="1/s", low=0.0, low_open=True)  # fmt: skip
    station_integral_gain: float = param(0.02, "station keeping: velocity per metre-second off the point "
                                         "(integral; cancels a steady drift)", unit="1/s^2", low=0.0)  # fmt: skip
    station_radius_m: float = param(2.0, "station keeping: within this of the point the buoy is on station",
                                    unit="m", low=0.0, low_open=True)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Command:
    stamp_ns: int
    vx: float  # east, m/s
    vy: float  # north, m/s
    rule: str  # which rule gave it (one of RULES)


@dataclass(frozen=True)
class Change:
    """The gate's rule changed: `rule` now gives the commands, for `why`."""

    rule: str
    previous: str
    why: str


class Gate:
    def __init__(self, rules: GateRules, geofence: Geofence | None = None, home: tuple[float, float] | None = None):
        self.rules, self.geofence, self.home = rules, geofence, home
        self.timeout_ns = round(rules.pose_timeout_s * NS_PER_S)
        self.estop = self.hold = self.returning = False
        self.pose: tuple[int, float, float] | None = None  # stamp, x, y
        self.return_point: tuple[float, float] | None = None
        self.fenced = False  # steering back inside the geofence
        self.integral = (0.0, 0.0)  # station keeping's integral of the error, m s
        self.controlled_ns: int | None = None  # clock of the last station-keeping step
        self.rule = "pose_stale"
        self.why = "no pose yet"

    # ---- inputs ----

    def on_pose(self, stamp_ns: int, x: float, y: float) -> None:
        if self.pose is None or stamp_ns >= self.pose[0]:
            self.pose = (stamp_ns, x, y)

    def set_estop(self, engaged: bool) -> None:
        self.estop = engaged

    def set_hold(self, engaged: bool) -> None:
        self.hold = engaged

    def set_return(self, engaged: bool) -> str:
        """Start (or stop) returning: to the point set last, else home, else where the buoy is now. What it
        does, in words."""
        self.returning = engaged
        self.integral, self.controlled_ns = (0.0, 0.0), None
        if not engaged:
            return "return released"
        if self.return_point is None:
            self.return_point = self.home or (self.pose[1:] if self.pose else None)
        if self.return_point is None:
            return "returning to where the first pose will be"
        return f"returning to ({self.return_point[0]:.2f}, {self.return_point[1]:.2f}) m"

    def set_return_point(self, x: float, y: float) -> None:
        self.return_point = (x, y)
        self.integral, self.controlled_ns = (0.0, 0.0), None

    # ---- the rule in force ----

    def pose_age_ns(self, now_ns: int) -> int | None:
        return None if self.pose is None else now_ns - self.pose[0]

    def evaluate(self, now_ns: int) -> Change | None:
        """Decide which rule is in force at `now_ns`; the change, if it changed."""
        rule, why = self._rule(now_ns)
        if rule == self.rule:
            self.why = why
            return None
        change = Change(rule, self.rule, why)
        self.rule, self.why = rule, why
        return change

    def _rule(self, now_ns: int) -> tuple[str, str]:
        if self.estop:
            return "emergency_stop", "emergency stop engaged"
        if self.hold:
            return "operator_hold", "held by the operator"
        age = self.pose_age_ns(now_ns)
        if age is None:
            return "pose_stale", "no pose yet"
        if age > self.timeout_ns:
            return "pose_stale", f"GPS lost: the newest pose is {age / NS_PER_S:.1f} s old"
        if self.geofence is not None:
            depth = self.geofence.depth(self.pose[1:])
            if depth < 0.0 or (self.fenced and depth < self.rules.geofence_margin_m):
                self.fenced = True
                return "geofence", f"outside the geofence: {depth:.1f} m inside, returning"
            self.fenced = False
        if self.returning:
            if self.return_point is None:
                self.return_point = self.pose[1:]
            x, y = self.return_point
            off = math.hypot(x - self.pose[1], y - self.pose[2])
            where = "on station" if off <= self.rules.station_radius_m else "returning"
            return "return_to_point", f"{where}: ({x:.2f}, {y:.2f}) m, {off:.1f} m off"
        return "agent", "passing the agent's command"

    # ---- commands ----

    def command(
        self, now_ns: int, stamp_ns: int, agent: tuple[float, float] | None
    ) -> tuple[Command | None, Change | None]:
        """The command to send at `now_ns`, stamped `stamp_ns`: the agent's velocity `agent` if no rule
        overrides it (None when there is no agent command: then only an override is sent)."""
        change = self.evaluate(now_ns)
        rule = self.rule
        if rule == "agent":
            return (None if agent is None else Command(stamp_ns, *agent, rule)), change
        if rule == "geofence":
            return Command(stamp_ns, *self._back_inside(), rule), change
        if rule == "return_to_point":
            return Command(stamp_ns, *self._station_keeping(now_ns), rule), change
        return Command(stamp_ns, 0.0, 0.0, rule), change

    def _back_inside(self) -> tuple[float, float]:
        """return_speed toward the inside: to the nearest border point when outside, away from it inside."""
        fence, p = self.geofence, self.pose[1:]
        q = fence.nearest_border_point(p)
        dx, dy = q[0] - p[0], q[1] - p[1]
        distance = math.hypot(dx, dy)
        if distance < TINY:
            dx, dy, distance = *self._inward_normal(q), 1.0
        elif fence.contains(p):
            dx, dy = -dx, -dy
        speed = self.rules.return_speed / distance
        return dx * speed, dy * speed

    def _inward_normal(self, q: tuple[float, float]) -> tuple[float, float]:
        """The unit normal into the fence of the edge nearest to border point `q`."""
        v, n = self.geofence.vertices, len(self.geofence.vertices)
        edges = [(v[i], v[(i + 1) % n]) for i in range(n)]
        a, b = min(edges, key=lambda e: _distance_to_segment(q, *e))
        dx, dy = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dx, dy) * (1.0 if signed_area(v) > 0 else -1.0)  # counter-clockwise: inside is left
        return -dy / length, dx / length

    def _station_keeping(self, now_ns: int) -> tuple[float, float]:
        """PI control toward the return point, at most return_speed; the integral stops growing while
        the command is saturated (anti-windup)."""
        (x, y), (_, px, py) = self.return_point, self.pose
        ex, ey = x - px, y - py
        dt = 0.0 if self.controlled_ns is None else min(now_ns - self.controlled_ns, self.timeout_ns) / NS_PER_S
        self.controlled_ns = now_ns
        ix, iy = self.integral[0] + ex * dt, self.integral[1] + ey * dt
        kp, ki, limit = self.rules.station_gain, self.rules.station_integral_gain, self.rules.return_speed
        vx, vy = kp * ex + ki * ix, kp * ey + ki * iy
        speed = math.hypot(vx, vy)
        if speed > limit:
            vx, vy = vx * limit / speed, vy * limit / speed
        else:
            self.integral = (ix, iy)
        return vx, vy


def _distance_to_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    q = nearest_on_segment(p, a, b)
    return math.hypot(q[0] - p[0], q[1] - p[1])
