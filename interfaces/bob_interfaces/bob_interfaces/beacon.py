"""A buoy's beacon as a plain value, and its encoding as one row of numbers (the array layout of
beacon and inbox messages)."""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import NamedTuple

# The fields of a beacon row, and the mode codes of /bob_<i>/mode and /swarm/modes.
BEACON_FIELDS = ("sender", "step", "x", "y", "has_sighting", "sighting_x", "sighting_y", "sighting_step", "mode")
FIELDS = len(BEACON_FIELDS)
SEARCH, TRACK, DEAD = 0, 1, 255


class MessageError(ValueError):
    """A message that cannot be used; `reason` is a short counter key."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class Sighting(NamedTuple):
    """A target position and the step at which it was observed."""

    x: float
    y: float
    time: int


@dataclass(frozen=True)
class BeaconRow:
    """One buoy's broadcast of step `step`: its position, its own sighting (never a relayed one) or
    none, and the mode it recorded this step."""

    sender: int
    step: int
    x: float
    y: float
    sighting: Sighting | None
    tracking: bool


def scaled_row(row: BeaconRow, convert: Callable[[float], float]) -> BeaconRow:
    """The row with its positions (own and sighting) passed through `convert` (e.g. model units to metres)."""
    sighting = row.sighting and Sighting(convert(row.sighting.x), convert(row.sighting.y), row.sighting.time)
    return replace(row, x=convert(row.x), y=convert(row.y), sighting=sighting)


def beacon_values(row: BeaconRow) -> list[float]:
    has = row.sighting is not None
    sx, sy, st = row.sighting if has else (0.0, 0.0, 0)
    return [row.sender, row.step, row.x, row.y, float(has), sx, sy, st, float(row.tracking)]


def beacon_row(values: Sequence[float]) -> BeaconRow:
    """The row of `len(BEACON_FIELDS)` numbers as a BeaconRow, or MessageError naming what is wrong."""
    sender, step, x, y, has, sx, sy, st, mode = values
    if not all(math.isfinite(v) for v in values):
        raise MessageError("non_finite")
    if sender < 0 or step < 0 or not float(sender).is_integer() or not float(step).is_integer():
        raise MessageError("bad_id_or_step")
    sighting = None
    if has:
        if st < 0 or not float(st).is_integer():
            raise MessageError("bad_sighting_step")
        sighting = Sighting(sx, sy, int(st))
    return BeaconRow(int(sender), int(step), x, y, sighting, bool(mode))
