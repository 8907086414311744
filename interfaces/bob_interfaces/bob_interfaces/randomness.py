"""Counter-based random streams (docs/model.md section 6).

Every draw is a pure function of (run key, stream, step, draw index), so a lone agent node and the
batch simulator draw the same numbers without sharing any generator state. The hash is splitmix64's
finaliser applied in a fixed chain; `bob_sim.engine.jit_random` mirrors it for compiled code.
"""

import math
from enum import IntEnum

MASK64 = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
_MUL1 = 0xBF58476D1CE4E5B9
_MUL2 = 0x94D049BB133111EB
_UNIT = 1.0 / (1 << 53)


class StreamKind(IntEnum):
    """What a stream is for; combined with an entity index into a stream id."""

    AGENT_PLACEMENT = 1
    TARGET_PLACEMENT = 2
    TARGET = 3
    AGENT = 4
    LINK = 5  # index: the receiving buoy
    AGENT_NOISE = 6  # index: the buoy; its sensing noise and detection draws (docs/model.md section 9.2)


def mix64(z: int) -> int:
    """splitmix64 finaliser: a bijective avalanche hash of a 64-bit integer."""
    z &= MASK64
    z = ((z ^ (z >> 30)) * _MUL1) & MASK64
    z = ((z ^ (z >> 27)) * _MUL2) & MASK64
    return z ^ (z >> 31)


def run_key(seed: int, replica: int = 0) -> int:
    """The key of one replica of a seeded run; replicas get independent keys."""
    return mix64(mix64(seed + GOLDEN) + replica * GOLDEN)


def stream_id(kind: StreamKind, index: int) -> int:
    """The id of entity `index`'s stream of the given kind."""
    return (int(kind) << 32) | index


def uniform(key: int, stream: int, step: int, draw: int) -> float:
    """A uniform number in [0, 1) for draw `draw` of `stream` at `step` under `key`."""
    h = mix64(key ^ mix64(stream + GOLDEN))
    h = mix64(h ^ mix64(step + 2 * GOLDEN))
    h = mix64(h ^ mix64(draw + 3 * GOLDEN))
    return (h >> 11) * _UNIT


def normal_pair(u1: float, u2: float) -> tuple[float, float]:
    """Two independent N(0, 1) numbers from two U[0, 1) numbers (Box-Muller; 1 - u1 keeps the log finite)."""
    radius = math.sqrt(-2.0 * math.log(1.0 - u1))
    angle = 2.0 * math.pi * u2
    return radius * math.cos(angle), radius * math.sin(angle)
