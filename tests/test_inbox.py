"""The vectorised inbox check equals decoding and checking each row alone, on valid and broken rows."""

import math

import numpy as np
import pytest

from bob_agent.inbox import check_inbox
from bob_interfaces.beacon import FIELDS, BeaconRow, MessageError, beacon_row


def one_by_one(rows: list[list[float]], buoy: int, fleet: int, half: float | None, now: int, max_age: int):
    """The rules stated row by row: decoding first, then the buoy's own checks, the first failure counts."""
    usable, dropped = [], {}

    def inside(x: float, y: float) -> bool:
        return half is None or (abs(x) <= half and abs(y) <= half)

    for values in rows:
        try:
            row = beacon_row(values)
        except MessageError as error:
            dropped[error.reason] = dropped.get(error.reason, 0) + 1
            continue
        checks = [
            ("own_id", row.sender == buoy),
            ("unknown_sender", bool(fleet) and row.sender >= fleet),
            ("outside_arena", not inside(row.x, row.y) or (row.sighting is not None and not inside(*row.sighting[:2]))),
            ("future", row.step > now),
            ("sighting_after_stamp", row.sighting is not None and row.sighting.time > row.step),
            ("stale", now - row.step > max_age),
        ]
        reason = next((name for name, failed in checks if failed), None)
        if reason:
            dropped[reason] = dropped.get(reason, 0) + 1
        else:
            usable.append(row)
    return usable, dropped


def random_rows(rng: np.random.Generator, n: int) -> list[list[float]]:
    rows = []
    for _ in range(n):
        has = float(rng.random() < 0.4)
        row = [float(rng.integers(-1, 14)), float(rng.integers(-1, 25)), *rng.uniform(-6, 6, 2), has,
               *rng.uniform(-6, 6, 2), float(rng.integers(-1, 25)), float(rng.random() < 0.5)]  # fmt: skip
        broken = rng.integers(0, 12)
        if broken == 0:
            row[rng.integers(0, FIELDS)] = rng.choice([math.nan, math.inf, -math.inf])
        elif broken == 1:
            row[rng.integers(0, 2)] += 0.5  # a fractional id or step
        elif broken == 2:
            row[7] += 0.25  # a fractional sighting step (matters only with a sighting)
        rows.append(row)
    return rows


@pytest.mark.parametrize("half", [None, 5.0])
def test_the_vectorised_check_equals_the_row_by_row_rules(half: float | None) -> None:
    rng = np.random.default_rng(7)
    kept, reasons = 0, set()
    for trial in range(300):
        rows = random_rows(rng, int(rng.integers(0, 40)))
        args = (
            int(rng.integers(0, 12)),
            int(rng.choice([0, 12])),
            half,
            int(rng.integers(0, 25)),
            int(rng.integers(0, 4)),
        )
        flat = [v for row in rows for v in row]
        got = check_inbox(flat, *args)
        want = one_by_one(rows, *args)
        assert got == want, f"trial {trial}"
        assert all(isinstance(r, BeaconRow) and type(r.sender) is int for r in got[0])
        kept, reasons = kept + len(got[0]), reasons | {*got[1]}
    assert kept > 100 and len(reasons) == (
        8 if half is None else 9
    )  # usable rows and every reason: the comparison bites


def test_a_partial_row_is_a_bad_shape() -> None:
    with pytest.raises(MessageError, match="bad_shape"):
        check_inbox([1.0] * (FIELDS + 1), 0, 0, None, 5, 1)
