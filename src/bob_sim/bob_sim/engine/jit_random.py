"""Compiled mirror of `bob_interfaces.randomness`: the same numbers from inside numba kernels."""

import numpy as np

from bob_interfaces.randomness import GOLDEN, MASK64, StreamKind
from bob_sim.engine.compiled import compiled

_G1 = np.uint64(GOLDEN)
_G2 = np.uint64((2 * GOLDEN) & MASK64)
_G3 = np.uint64((3 * GOLDEN) & MASK64)
_MUL1 = np.uint64(0xBF58476D1CE4E5B9)
_MUL2 = np.uint64(0x94D049BB133111EB)
_S11 = np.uint64(11)
_S27 = np.uint64(27)
_S30 = np.uint64(30)
_S31 = np.uint64(31)
_S32 = np.uint64(32)
_UNIT = 1.0 / (1 << 53)

AGENT = np.uint64(int(StreamKind.AGENT))
TARGET = np.uint64(int(StreamKind.TARGET))
LINK = np.uint64(int(StreamKind.LINK))
AGENT_NOISE = np.uint64(int(StreamKind.AGENT_NOISE))


@compiled()
def mix64(z: np.uint64) -> np.uint64:
    z = (z ^ (z >> _S30)) * _MUL1
    z = (z ^ (z >> _S27)) * _MUL2
    return z ^ (z >> _S31)


@compiled()
def stream_id(kind: np.uint64, index: int) -> np.uint64:
    return (kind << _S32) | np.uint64(index)


@compiled(inline="always")
def stream_at(key: np.uint64, stream: np.uint64, step: int) -> np.uint64:
    """The hash that every draw of `stream` at `step` starts from: computed once, it serves many draws."""
    h = mix64(np.uint64(key) ^ mix64(np.uint64(stream) + _G1))
    return mix64(h ^ mix64(np.uint64(step) + _G2))


@compiled(inline="always")
def uniform_at(start: np.uint64, draw: int) -> float:
    """U[0, 1) for draw `draw` of the stream and step that `start` (from stream_at) stands for."""
    h = mix64(start ^ mix64(np.uint64(draw) + _G3))
    return float(h >> _S11) * _UNIT


@compiled()
def uniform(key: np.uint64, stream: np.uint64, step: int, draw: int) -> float:
    """U[0, 1) for draw `draw` of `stream` at `step` (arguments cast so int64 never mixes in)."""
    return uniform_at(stream_at(key, stream, step), draw)
