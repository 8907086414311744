"""An inbox checked row by row at once (numpy): the rows a buoy may use, and why the others are dropped.

The same checks, in the same order, as decoding each row (bob_interfaces.beacon.beacon_row) and then
AgentCore's row rules: a row fails on the first check it fails, and the usable rows come out as the
BeaconRows that decoding them one by one gives, in their order in the message.
"""

from collections.abc import Sequence

import numpy as np

from bob_interfaces.beacon import FIELDS, BeaconRow, MessageError, Sighting

# Reasons in the order they are checked (decoding first, then the buoy's rules).
REASONS = (
    "non_finite",
    "bad_id_or_step",
    "bad_sighting_step",
    "own_id",
    "unknown_sender",
    "outside_arena",
    "future",
    "sighting_after_stamp",
    "stale",
)


def _integer(values: np.ndarray) -> np.ndarray:
    return np.floor(values) == values


POSITIONS = [2, 3, 5, 6]  # the columns x, y, sighting_x, sighting_y


def check_inbox(
    data: Sequence[float],
    buoy_id: int,
    fleet_size: int,
    half: float | None,
    now: int,
    max_age: int,
    metres_per_unit: float = 1.0,
) -> tuple[list[BeaconRow], dict[str, int]]:
    """The usable rows of an inbox's `data` (positions in metres, `metres_per_unit` of them to a model
    unit) in model units, and {reason: rows dropped}; `half`: the arena's half side in model units
    (None: no bound). MessageError("bad_shape") if `data` is not whole rows."""
    if len(data) % FIELDS:
        raise MessageError("bad_shape")
    rows = np.array(data, dtype=np.float64).reshape(-1, FIELDS)
    with np.errstate(invalid="ignore", over="ignore"):  # a non-finite row is dropped as "non_finite" below
        rows[:, POSITIONS] /= metres_per_unit
        sender, step, x, y, has, sx, sy, st, _ = rows.T
        finite = np.isfinite(rows).all(axis=1)
        has_sighting = has != 0
        if half is None:
            inside = sight_inside = np.ones(len(rows), dtype=bool)
        else:
            inside = (np.abs(x) <= half) & (np.abs(y) <= half)
            sight_inside = (np.abs(sx) <= half) & (np.abs(sy) <= half)
        failed = [
            ~finite,
            (sender < 0) | (step < 0) | ~_integer(sender) | ~_integer(step),
            has_sighting & ((st < 0) | ~_integer(st)),
            sender == buoy_id,
            (sender >= fleet_size) if fleet_size else np.zeros(len(rows), dtype=bool),
            ~inside | (has_sighting & ~sight_inside),
            step > now,
            has_sighting & (st > step),
            now - step > max_age,
        ]
    reason = np.select(failed, np.arange(len(REASONS)), default=-1)
    counts = np.bincount(reason[reason >= 0], minlength=len(REASONS))
    dropped = {REASONS[i]: int(c) for i, c in enumerate(counts) if c}
    usable = [
        BeaconRow(int(s), int(t), px, py, Sighting(qx, qy, int(qt)) if h else None, bool(m))
        for s, t, px, py, h, qx, qy, qt, m in rows[reason < 0].tolist()
    ]
    return usable, dropped
