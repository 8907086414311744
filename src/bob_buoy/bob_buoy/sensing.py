"""The sensor bridge's core: contacts seen in the body frame (x forward, y left, metres; a sensor that
gives range r and bearing b, counter-clockwise from the bow, gives x = r cos b, y = r sin b), with the
buoy's position (the GPS bridge's pose) and heading (the IMU) at the contacts' time -> detections in
`map`. A contact waits until the position and heading at its time are known (a sample at or after its
stamp), or until it is `max_age_s` old on the clock, when the newest ones before it are used if they
are at most `max_age_s` older than it."""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from bob_buoy.frames import BODY_FRAME, body_to_map, wrap
from bob_buoy.history import History
from bob_interfaces.params import Param, check_fields, param

NS_PER_S = 1_000_000_000
PENDING = 16
Position = tuple[float, float]
FRAME_PARAM = Param(BODY_FRAME, "frame_id the contacts must carry (the buoy's body frame)")


def blend_position(a: Position, b: Position, w: float) -> Position:
    return a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])


def blend_yaw(a: float, b: float, w: float) -> float:
    return wrap(a + w * wrap(b - a))


@dataclass(frozen=True)
class SensingRules:
    max_age_s: float = param(1.0, "how long a contact may wait for the position and heading at its time, and how "
                             "much older than it the newest ones may be", unit="s", low=0.0, low_open=True)  # fmt: skip
    max_range_m: float = param(1000.0, "contacts farther from the buoy than this are rejected (out_of_range)",
                               unit="m", low=0.0, low_open=True)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Detections:
    stamp_ns: int
    points: list[Position]  # map, m


class SensorCore:
    """Positions and headings in, contacts in; detections in map out, or rejected with a reason."""

    def __init__(self, rules: SensingRules) -> None:
        self.rules = rules
        self.max_age_ns = round(rules.max_age_s * NS_PER_S)
        self.positions: History[Position] = History(blend_position)
        self.headings: History[float] = History(blend_yaw)
        self.pending: list[tuple[int, list[Position]]] = []
        self.rejected: dict[str, int] = {}

    def reject(self, reason: str, count: int = 1) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + count

    def on_position(self, stamp_ns: int, x: float, y: float, now_ns: int) -> list[Detections]:
        if not self.positions.add(stamp_ns, (x, y)):
            self.reject("pose_stale")
        return self.resolve(now_ns)

    def on_heading(self, stamp_ns: int, yaw: float, now_ns: int) -> list[Detections]:
        if not self.headings.add(stamp_ns, yaw):
            self.reject("heading_stale")
        return self.resolve(now_ns)

    def on_contacts(self, stamp_ns: int, points: Sequence[Position], now_ns: int) -> list[Detections]:
        """Body-frame contacts (checked finite and in range here; the node checks the frame and stamp)."""
        if not all(math.isfinite(f) and math.isfinite(left) for f, left in points):
            self.reject("contacts_non_finite")
            return []
        if any(math.hypot(f, left) > self.rules.max_range_m for f, left in points):
            self.reject("contacts_out_of_range")
            return []
        if self.pending and stamp_ns <= self.pending[-1][0]:
            self.reject("contacts_stale")
            return []
        self.pending.append((stamp_ns, list(points)))
        if len(self.pending) > PENDING:
            self.pending.pop(0)
            self.reject("contacts_backlog")
        return self.resolve(now_ns)

    def resolve(self, now_ns: int) -> list[Detections]:
        """The pending contacts whose time is covered, or that waited long enough, in map; in stamp order."""
        out: list[Detections] = []
        while self.pending:
            stamp, points = self.pending[0]
            covered = self.positions.covers(stamp) and self.headings.covers(stamp)
            if not covered and now_ns - stamp < self.max_age_ns:
                break
            self.pending.pop(0)
            position, yaw = self.positions.at(stamp, self.max_age_ns), self.headings.at(stamp, self.max_age_ns)
            if position is None:
                self.reject("contacts_no_pose")
            elif yaw is None:
                self.reject("contacts_no_heading")
            else:
                out.append(Detections(stamp, [body_to_map(*position, yaw, f, left) for f, left in points]))
        return out
