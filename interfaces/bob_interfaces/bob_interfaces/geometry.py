"""Planar vector helpers of the model, shared by agents, targets and the world.

Written with plain float arithmetic in a fixed order, so that the compiled batch kernels, which
mirror these functions, give bit-identical results.
"""

import math
from collections.abc import Iterable

Point = tuple[float, float]


def within(a: Point, b: Point, radius: float) -> bool:
    """|a - b| <= radius, compared in squares."""
    dx = a[0] - b[0]
    dy = a[1] - b[1]
    return dx * dx + dy * dy <= radius * radius


def power(base: float, exponent: float) -> float:
    """base ** exponent, by exact repeated squaring when the exponent is a whole number."""
    n = int(exponent)
    if n != exponent:
        return base**exponent
    result = 1.0
    while n:
        if n & 1:
            result *= base
        base *= base
        n >>= 1
    return result


def repulsion(
    x: float, y: float, sources: Iterable[tuple[float, float]], strength: float, exponent: float, eps: float
) -> tuple[float, float]:
    """Sum over sources j of (strength / r_j)^exponent * (p - p_j) / r_j, r_j = max(|p - p_j|, eps)."""
    vx = vy = 0.0
    for sx, sy in sources:
        dx = x - sx
        dy = y - sy
        r = max(math.sqrt(dx * dx + dy * dy), eps)
        scale = power(strength / r, exponent) / r
        vx += scale * dx
        vy += scale * dy
    return vx, vy


def repulsion_strength(radius: float, count: int) -> float:
    """a = sqrt(pi * radius^2 / count): the strength that spreads `count` neighbours over a disc."""
    return math.sqrt(math.pi * radius * radius / count)


def cap_speed(vx: float, vy: float, v_max: float) -> tuple[float, float]:
    """Scale (vx, vy) down to length v_max when it is longer."""
    speed = math.sqrt(vx * vx + vy * vy)
    if speed > v_max:
        return v_max * vx / speed, v_max * vy / speed
    return vx, vy


def heading(previous: Point, now: Point, held: float) -> float:
    """The yaw (radians, counter-clockwise from x) of the move from `previous` to `now`; `held` if none."""
    if now == previous:
        return held
    return math.atan2(now[1] - previous[1], now[0] - previous[0])
