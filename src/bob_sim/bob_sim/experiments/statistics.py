"""Uncertainty over replicas: Student-t estimates of means and their combinations, and a parametric bootstrap.

Each replica's Xi or Theta is the time average of one independent run, so the replica values of a grid point
are independent and close to normal. A point's mean gets a Student-t interval with n - 1 degrees of freedom;
a difference or other linear combination of points gets the Welch-Satterthwaite degrees of freedom. A quantity
that is not linear in the means (where a curve peaks, where it crosses a level) gets a percentile interval from
a parametric bootstrap: every point's mean redrawn as mean + SE * t(n - 1). Resampling the replicas themselves
would not do at n = 3: a 95% interval would be the range of the three values, which holds the mean 75% of the
time. Nothing here runs a simulation or touches a file.
"""

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

LEVEL = 0.95  # the confidence level of every interval unless a claim asks for more
DRAWS = 20_000  # bootstrap redraws: enough for the tails of a Bonferroni level over a few dozen comparisons
BOOTSTRAP_SEED = 20_230_711  # the seed of the bootstrap's streams, so every verdict is reproducible


class Uncertain(Protocol):
    """A quantity with a point value and an interval at any confidence level."""

    @property
    def value(self) -> float: ...

    def interval(self, level: float = LEVEL) -> tuple[float, float]: ...


@functools.cache
def t_quantile(p: float, df: float) -> float:
    """The p-quantile of Student's t with finite `df` >= 1 degrees of freedom, p in (0, 1).

    The CDF is integrated on u = arctan(x), where the density times sec^2(u) is smooth and bounded on
    [0, pi/2) for df >= 1, then inverted by bisection on u.
    """
    if not 0 < p < 1 or not 1 <= df < math.inf:
        raise ValueError(f"t_quantile needs 0 < p < 1 and df >= 1, got p={p}, df={df}")
    if p < 0.5:
        return -t_quantile(1 - p, df)
    log_c = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)

    def half_mass(u: float) -> float:  # P(0 <= T <= tan u)
        grid = np.linspace(0.0, u, 2001)
        x = np.tan(grid)
        f = np.exp(log_c - (df + 1) / 2 * np.log1p(x * x / df)) / np.cos(grid) ** 2
        h = u / 2000
        return float(h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum()))

    low, high = 0.0, math.pi / 2
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (middle, high) if half_mass(middle) < p - 0.5 else (low, middle)
    return math.tan((low + high) / 2)


@dataclass(frozen=True)
class Estimate:
    """A mean (or a linear combination of independent means) with its standard error and degrees of freedom."""

    value: float
    se: float
    df: float

    def interval(self, level: float = LEVEL) -> tuple[float, float]:
        """The two-sided Student-t interval at `level`."""
        if self.se == 0:
            return self.value, self.value
        half = t_quantile(0.5 + level / 2, self.df) * self.se
        return self.value - half, self.value + half

    def __add__(self, other: "Estimate | float") -> "Estimate":
        if not isinstance(other, Estimate):
            return Estimate(self.value + other, self.se, self.df)
        variance = self.se**2 + other.se**2
        parts = sum(v**2 / df for v, df in ((self.se**2, self.df), (other.se**2, other.df)) if v > 0)
        return Estimate(self.value + other.value, math.sqrt(variance), variance**2 / parts if parts else math.inf)

    __radd__ = __add__

    def __mul__(self, factor: float) -> "Estimate":
        return Estimate(self.value * factor, abs(factor) * self.se, self.df)

    __rmul__ = __mul__

    def __neg__(self) -> "Estimate":
        return self * -1.0

    def __sub__(self, other: "Estimate | float") -> "Estimate":
        return self + -other

    def __rsub__(self, other: float) -> "Estimate":
        return -self + other


def estimate(values: Sequence[float]) -> Estimate:
    """The mean of independent replica values, its standard error, and n - 1 degrees of freedom (n >= 2)."""
    data = np.asarray(values, dtype=float)
    if data.size < 2:
        raise ValueError(f"an estimate needs at least 2 replicas, got {data.size}")
    return Estimate(float(data.mean()), float(data.std(ddof=1) / math.sqrt(data.size)), data.size - 1.0)


@dataclass(frozen=True)
class Draws:
    """A derived quantity: its value on the data, and its bootstrap redraws (inf where it leaves the grid)."""

    value: float
    draws: np.ndarray

    def interval(self, level: float = LEVEL) -> tuple[float, float]:
        """The percentile interval at `level` (quantiles of the redraws, as values that occurred)."""
        tail = (1 - level) / 2
        low, high = np.quantile(self.draws, [tail, 1 - tail], method="inverted_cdf")
        return float(low), float(high)

    def map(self, function: Callable[[np.ndarray], np.ndarray]) -> "Draws":
        """The quantity function(self), on the value and on every redraw."""
        return Draws(float(function(np.asarray(self.value))), function(self.draws))

    def __add__(self, other: "Draws | float") -> "Draws":
        if isinstance(other, Draws):
            return Draws(self.value + other.value, self.draws + other.draws)
        return Draws(self.value + other, self.draws + other)

    __radd__ = __add__

    def __neg__(self) -> "Draws":
        return Draws(-self.value, -self.draws)

    def __sub__(self, other: "Draws | float") -> "Draws":
        return self + -other

    def __rsub__(self, other: float) -> "Draws":
        return -self + other


def redraw(estimates: Sequence[Estimate], keys: Sequence[str], count: int = DRAWS) -> np.ndarray:
    """(count, len(estimates)) redraws of the means, each mean + SE * t(df), independently. Each estimate draws
    from its own stream, seeded by its key (the point it stands for), so that its redraws depend on nothing
    else: more replicas at one point move no other point's redraws (a shared stream's t draws would)."""
    if len(keys) != len(estimates) or len(set(keys)) != len(keys):
        raise ValueError("redraw needs one distinct key per estimate")
    means = np.array([e.value for e in estimates])
    spread = np.array([e.se for e in estimates])
    streams = [np.random.default_rng([BOOTSTRAP_SEED, *key.encode()]) for key in keys]
    t = [stream.standard_t(e.df, count) for stream, e in zip(streams, estimates, strict=True)]
    return means + spread * np.stack(t, axis=1)


def peak(
    xs: Sequence[float], estimates: Sequence[Estimate], name: str, along: Sequence[Estimate] = ()
) -> tuple[Draws, Draws]:
    """Where the curve `name` peaks (the x of its largest mean, the first on ties), and the value there of a
    companion curve `along` (default: the curve itself), both with bootstrap redraws: each redraw of the curve has
    its own peak, and the companion is read at that peak, so its interval carries the uncertainty of where the
    peak is."""
    if not xs or len(xs) != len(estimates) or (along and len(along) != len(xs)):
        raise ValueError("peak needs one estimate per x, at least one")
    along = along or estimates
    grid = np.asarray(xs, dtype=float)
    best = int(np.argmax([e.value for e in estimates]))
    index = np.argmax(redraw(estimates, _keys(name, xs)), axis=1)
    there = redraw(along, _keys(f"{name} along", xs))[np.arange(index.size), index]
    return Draws(float(grid[best]), grid[index]), Draws(along[best].value, there)


def crossings(xs: Sequence[float], ys: np.ndarray, level: float) -> np.ndarray:
    """Per row of ys (curves over ascending xs > 0), the x at which y first rises to `level`, interpolated in log x;
    0 where the first point is already at or above it (below the grid), inf where the curve never reaches it."""
    x = np.log(np.asarray(xs, dtype=float))
    y = np.atleast_2d(ys)
    above = y >= level
    first = np.argmax(above, axis=1)
    result = np.full(y.shape[0], np.inf)
    inside = above.any(axis=1) & (first > 0)
    result[above[:, 0]] = 0.0
    rows, i = np.nonzero(inside)[0], first[inside]
    y0, y1 = y[rows, i - 1], y[rows, i]
    fraction = (level - y0) / (y1 - y0)
    result[rows] = np.exp(x[i - 1] + fraction * (x[i] - x[i - 1]))
    return result


def crossing(xs: Sequence[float], estimates: Sequence[Estimate], level: float, name: str) -> Draws:
    """Where the rising curve `name` first reaches `level` (see `crossings`), with its bootstrap redraws (the same
    redraws of the curve at every level)."""
    order = np.argsort(xs)
    grid = np.asarray(xs, dtype=float)[order]
    ordered = [estimates[i] for i in order]
    value = crossings(grid, np.array([e.value for e in ordered]), level)[0]
    return Draws(float(value), crossings(grid, redraw(ordered, _keys(name, grid)), level))


def _keys(name: str, xs: Sequence[float]) -> list[str]:
    """The redraw keys of a curve's points: its name and each x."""
    return [f"{name} x={float(x)!r}" for x in xs]


def interpolate(xs: Sequence[float], estimates: Sequence[Estimate], at: float) -> Estimate:
    """The curve's value at `at`, linear in log x between the two grid points that bracket it."""
    order = np.argsort(xs)
    grid = np.log(np.asarray(xs, dtype=float)[order])
    u = math.log(at)
    if not grid[0] <= u <= grid[-1]:
        raise ValueError(f"interpolate: {at} is outside the grid [{math.exp(grid[0])}, {math.exp(grid[-1])}]")
    i = min(int(np.searchsorted(grid, u, side="right")), len(grid) - 1)
    weight = (u - grid[i - 1]) / (grid[i] - grid[i - 1])
    return (1 - weight) * estimates[order[i - 1]] + weight * estimates[order[i]]
