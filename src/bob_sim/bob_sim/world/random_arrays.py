"""`bob_interfaces.randomness.uniform` over numpy arrays: the same numbers, many at once.

The world draws one number per (recipient, sender) pair per step for its link; numpy's uint64
arithmetic wraps like the 64-bit hash it mirrors, so every element equals the scalar draw.
"""

import numpy as np

from bob_interfaces.randomness import GOLDEN, MASK64

_G1, _G2, _G3 = (np.uint64((n * GOLDEN) & MASK64) for n in (1, 2, 3))
_MUL1 = np.uint64(0xBF58476D1CE4E5B9)
_MUL2 = np.uint64(0x94D049BB133111EB)
_UNIT = 1.0 / (1 << 53)


def _mix64(z: np.ndarray) -> np.ndarray:
    z = (z ^ (z >> np.uint64(30))) * _MUL1
    z = (z ^ (z >> np.uint64(27))) * _MUL2
    return z ^ (z >> np.uint64(31))


def uniform(key: int, streams: np.ndarray, step: int, draws: np.ndarray) -> np.ndarray:
    """U[0, 1) for every (stream, draw) pair broadcast from `streams` and `draws` (uint64 arrays)."""
    h = _mix64(np.uint64(key) ^ _mix64(streams.astype(np.uint64) + _G1))
    h = _mix64(h ^ _mix64(np.array([step], np.uint64) + _G2))
    h = _mix64(h ^ _mix64(draws.astype(np.uint64) + _G3))
    return (h >> np.uint64(11)).astype(np.float64) * _UNIT
