"""Pure analysis of sweep rows: replicas aggregated to mean ± standard error, optima, trends, phases.

Nothing here runs a simulation or touches a file; every function maps numbers to numbers, so each is
tested on synthetic data whose answer is known.
"""

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

METRICS = ("xi", "theta")
Z = 2.0  # two standard errors: the margin for "differs beyond noise"


@dataclass(frozen=True)
class Estimate:
    """A mean over replicas and its standard error (nan with a single replica)."""

    mean: float
    se: float

    @property
    def spread(self) -> float:
        """The standard error, counted as 0 when unknown."""
        return 0.0 if math.isnan(self.se) else self.se


def mean_se(values: Sequence[float]) -> Estimate:
    """Mean and standard error (sample standard deviation / sqrt(n)) of `values`."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        raise ValueError("mean_se of no values")
    se = float(data.std(ddof=1) / math.sqrt(data.size)) if data.size > 1 else math.nan
    return Estimate(float(data.mean()), se)


def aggregate(rows: Iterable[dict], keys: Sequence[str]) -> list[dict]:
    """One record per distinct point (the values of `keys`), in first-seen order:
    the key values, `replicas`, and `<metric>_mean`, `<metric>_se` for xi and theta."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    points = []
    for values, members in groups.items():
        point: dict = dict(zip(keys, values, strict=True))
        point["replicas"] = len(members)
        for metric in METRICS:
            estimate = mean_se([m[metric] for m in members])
            point[f"{metric}_mean"], point[f"{metric}_se"] = estimate.mean, estimate.se
        points.append(point)
    return points


def where(points: Iterable[dict], fixed: dict[str, object]) -> list[dict]:
    """The points whose values equal `fixed` on every given key."""
    return [p for p in points if all(p[k] == v for k, v in fixed.items())]


def series(points: Iterable[dict], x: str, metric: str = "xi") -> tuple[list, list[Estimate]]:
    """(x values ascending, the metric's estimates) along one curve."""
    ordered = sorted(points, key=lambda p: p[x])
    return [p[x] for p in ordered], [Estimate(p[f"{metric}_mean"], p[f"{metric}_se"]) for p in ordered]


def exceeds(a: Estimate, b: Estimate, z: float = Z) -> bool:
    """a is larger than b by more than z combined standard errors."""
    return a.mean - b.mean > z * math.hypot(a.spread, b.spread)


@dataclass(frozen=True)
class Optimum:
    """The grid value of the largest mean, its estimate, and every value not distinguishable from it."""

    x: object
    best: Estimate
    near: tuple
    interior: bool  # the best beats both ends of the grid beyond noise

    @property
    def low(self) -> object:
        return min(self.near)

    @property
    def high(self) -> object:
        return max(self.near)


def optimum(xs: Sequence, estimates: Sequence[Estimate], z: float = Z) -> Optimum:
    """The argmax of the means (first on ties); `near` = values whose mean is within z combined SE of it."""
    if not xs or len(xs) != len(estimates):
        raise ValueError("optimum needs one estimate per x, at least one")
    index = int(np.argmax([e.mean for e in estimates]))
    best = estimates[index]
    near = tuple(x for x, e in zip(xs, estimates, strict=True) if not exceeds(best, e, z))
    interior = 0 < index < len(xs) - 1 and exceeds(best, estimates[0], z) and exceeds(best, estimates[-1], z)
    return Optimum(xs[index], best, near, interior)


def ranks(values: Sequence[float]) -> np.ndarray:
    """Ranks 1..n, ties given their average rank."""
    data = np.asarray(values, dtype=float)
    order = np.argsort(data, kind="stable")
    result = np.empty(data.size)
    result[order] = np.arange(1, data.size + 1)
    for value in np.unique(data):
        tied = data == value
        result[tied] = result[tied].mean()
    return result


def rank_correlation(xs: Sequence[float], ys: Sequence[float]) -> float:
    """Spearman's rank correlation of ys with xs (nan when either is constant)."""
    if len(xs) != len(ys) or len(xs) < 2:
        raise ValueError("rank_correlation needs two equal-length sequences of at least 2 values")
    rx, ry = ranks(xs), ranks(ys)
    if rx.std() == 0 or ry.std() == 0:
        return math.nan
    return float(np.corrcoef(rx, ry)[0, 1])


def crossing(xs: Sequence[float], ys: Sequence[float], level: float, log_x: bool = True) -> float | None:
    """The x at which y first rises to `level` along ascending x, interpolated linearly (in log x when
    `log_x`) between the two grid points that bracket it; None when the grid does not bracket it
    (already at or above `level` at the first x, or never reaching it)."""
    order = np.argsort(xs)
    x = np.asarray(xs, dtype=float)[order]
    y = np.asarray(ys, dtype=float)[order]
    if y.size == 0 or y[0] >= level:
        return None
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return None
    i = int(above[0])
    u = np.log(x[i - 1 : i + 1]) if log_x else x[i - 1 : i + 1]
    fraction = (level - y[i - 1]) / (y[i] - y[i - 1])
    value = u[0] + fraction * (u[1] - u[0])
    return float(np.exp(value) if log_x else value)


@dataclass(frozen=True)
class Phases:
    """Density boundaries: below `low` Xi < low_level (no tracking), above `high` Xi >= high_level."""

    low: float | None
    high: float | None
    low_level: float
    high_level: float


def phases(densities: Sequence[float], xi: Sequence[float], low_level: float = 0.1, high_level: float = 0.9) -> Phases:
    """The low-phase and saturated-phase boundaries of an Xi(density) curve (agents per unit area)."""
    return Phases(crossing(densities, xi, low_level), crossing(densities, xi, high_level), low_level, high_level)
