"""A short history of a stamped signal (positions, headings), to look up its value at a given time."""

import bisect
from collections.abc import Callable
from typing import Generic, TypeVar

Value = TypeVar("Value")
DEPTH = 64


class History(Generic[Value]):
    """The newest `DEPTH` samples of a signal by stamp (ns); `blend(a, b, w)` interpolates between two values."""

    def __init__(self, blend: Callable[[Value, Value, float], Value]) -> None:
        self.blend = blend
        self.stamps: list[int] = []
        self.values: list[Value] = []

    def add(self, stamp_ns: int, value: Value) -> bool:
        """Keep a sample; False (kept nothing) for one not newer than the newest held."""
        if self.stamps and stamp_ns <= self.stamps[-1]:
            return False
        self.stamps.append(stamp_ns)
        self.values.append(value)
        if len(self.stamps) > DEPTH:
            del self.stamps[0], self.values[0]
        return True

    @property
    def newest(self) -> tuple[int, Value] | None:
        return (self.stamps[-1], self.values[-1]) if self.stamps else None

    def covers(self, stamp_ns: int) -> bool:
        """Whether a sample at or after `stamp_ns` is held (the value there needs no extrapolation)."""
        return bool(self.stamps) and self.stamps[-1] >= stamp_ns

    def at(self, stamp_ns: int, max_age_ns: int) -> Value | None:
        """The value at `stamp_ns`: a sample with that stamp, else interpolated between the samples around
        it, else the newest one before it if at most `max_age_ns` older; None if there is none."""
        i = bisect.bisect_left(self.stamps, stamp_ns)
        if i < len(self.stamps) and self.stamps[i] == stamp_ns:
            return self.values[i]
        if i == 0:
            return None
        before, value = self.stamps[i - 1], self.values[i - 1]
        if i < len(self.stamps):
            after = self.stamps[i]
            return self.blend(value, self.values[i], (stamp_ns - before) / (after - before))
        return value if stamp_ns - before <= max_age_ns else None
