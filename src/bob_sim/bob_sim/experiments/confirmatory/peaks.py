"""The smoothed optimum of a curve: a quadratic in log x fitted to the means over a fixed window.

The estimand of an optimum (k*, t_mem*) is the x at which the least-squares quadratic in u = log x through the
curve's mean Xi at the window's points is largest on the window [x_first, x_last]: its vertex when the fit is
concave with the vertex inside, else the better end. Unlike the grid's argmax it moves continuously with the
means, so on a plateau it stays a well-defined point whose bootstrap interval widens instead of jumping between
grid points. Xi there is the fit's value; Theta there is the curve's mean Theta interpolated linearly in u.

Its interval is the percentile interval of the same estimator on every bootstrap redraw of the means.
`coverage` measures by simulation how often that interval holds the estimand (tests/test_confirmatory.py, and
`bob-sim confirm coverage` on the exploratory curves, plateaus included).
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bob_sim.experiments.confirmatory.measures import Cell
from bob_sim.experiments.statistics import LEVEL, Draws


def fit_peak(xs: Sequence[float], curves: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u* = log x* on the window, the fitted value there) of each row of `curves` (..., n) over ascending xs."""
    u = np.log(np.asarray(xs, dtype=float))
    if u.size < 3 or np.any(np.diff(u) <= 0):
        raise ValueError("a peak fit needs at least 3 ascending x values")
    centre = u.mean()
    t = u - centre
    design = np.stack([np.ones_like(t), t, t * t], axis=1)
    a, b, c = np.moveaxis(np.asarray(curves, dtype=float) @ np.linalg.pinv(design).T, -1, 0)
    low, high = t[0], t[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(c < 0, np.clip(-b / (2 * c), low, high), low)
    candidates = np.stack([np.full_like(a, low), np.full_like(a, high), vertex])
    values = a + b * candidates + c * candidates**2
    best = np.argmax(values, axis=0)
    pick = np.take_along_axis(candidates, best[None], axis=0)[0]
    return pick + centre, np.take_along_axis(values, best[None], axis=0)[0]


def interpolate_at(xs: Sequence[float], curves: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Each row of `curves` (..., n) at its own log x `u` (...), linear in log x between the grid points."""
    grid = np.log(np.asarray(xs, dtype=float))
    u = np.clip(u, grid[0], grid[-1])
    i = np.clip(np.searchsorted(grid, u, side="right"), 1, grid.size - 1)
    w = (u - grid[i - 1]) / (grid[i] - grid[i - 1])
    lower = np.take_along_axis(curves, (i - 1)[..., None], axis=-1)[..., 0]
    upper = np.take_along_axis(curves, i[..., None], axis=-1)[..., 0]
    return (1 - w) * lower + w * upper


@dataclass(frozen=True)
class Peak:
    """A curve's smoothed optimum: where (x*), Xi there and Theta there, each with its redraws."""

    xs: tuple[float, ...]
    location: Draws  # x*
    xi: Draws
    theta: Draws

    def at_edge(self, level: float = LEVEL) -> bool:
        """Whether the location's interval reaches an end of the window (the window may not hold the peak)."""
        low, high = self.location.interval(level)
        return low <= self.xs[0] or high >= self.xs[-1]


def peak(xs: Sequence[float], cells: Sequence[Cell]) -> Peak:
    """The smoothed optimum of the curve through `cells` at `xs` (the window, ascending)."""
    if len(xs) != len(cells):
        raise ValueError("one cell per x")
    xi = np.array([c.xi.value for c in cells])
    theta = np.array([c.theta.value for c in cells])
    xi_draws = np.stack([c.draws[0] for c in cells], axis=-1)
    theta_draws = np.stack([c.draws[1] for c in cells], axis=-1)
    u, top = fit_peak(xs, xi)
    u_draws, top_draws = fit_peak(xs, xi_draws)
    there = interpolate_at(xs, theta, np.asarray(u))
    there_draws = interpolate_at(xs, theta_draws, u_draws)
    return Peak(
        tuple(float(x) for x in xs),
        Draws(float(np.exp(u)), np.exp(u_draws)),
        Draws(float(top), top_draws),
        Draws(float(there), there_draws),
    )


def coverage(
    xs: Sequence[float],
    replica_pools: Sequence[np.ndarray],
    replicas: int,
    datasets: int = 400,
    draws: int = 2000,
    seed: int = 0,
    theta_pools: Sequence[np.ndarray] | None = None,
) -> dict[str, float]:
    """By simulation: how often the 95% percentile interval of the smoothed peak (and of Theta there, with
    `theta_pools`) holds its estimand, and how often the percentile interval of the grid's argmax holds the true
    argmax. Each dataset draws `replicas` replicas per x from that x's pool of replica values (with replacement:
    the pool's mean is the truth, lost runs and all), then redraws the means `draws` times as the analysis does.
    The Xi and Theta of a replica are drawn together (the same pool row)."""
    rng = np.random.default_rng(seed)
    pools = [np.asarray(p, dtype=float) for p in replica_pools]
    thetas = [np.asarray(p, dtype=float) for p in theta_pools] if theta_pools is not None else None
    truth = np.array([p.mean() for p in pools])
    u_true, _ = fit_peak(xs, truth)
    theta_true = interpolate_at(xs, np.array([p.mean() for p in thetas]), np.asarray(u_true)) if thetas else None
    argmax_true = int(np.argmax(truth))
    held = {"location": 0, "theta": 0, "argmax": 0}
    tail = (1 - LEVEL) / 2
    for _ in range(datasets):
        picks = [rng.integers(0, p.size, replicas) for p in pools]
        sample = np.stack([p[i] for p, i in zip(pools, picks, strict=True)])  # (n, replicas)
        means, ses = sample.mean(axis=1), sample.std(axis=1, ddof=1) / np.sqrt(replicas)
        scale = np.sqrt(rng.chisquare(replicas - 1, (draws, 1)) / (replicas - 1))
        z = rng.standard_normal((draws, len(pools)))
        redrawn = means + ses * z / scale
        u_draws, _ = fit_peak(xs, redrawn)
        low, high = np.quantile(u_draws, [tail, 1 - tail], method="inverted_cdf")
        held["location"] += bool(low <= u_true <= high)
        index = np.argmax(redrawn, axis=1)
        a_low, a_high = np.quantile(index, [tail, 1 - tail], method="inverted_cdf")
        held["argmax"] += bool(a_low <= argmax_true <= a_high)
        if thetas is not None:
            t_sample = np.stack([p[i] for p, i in zip(thetas, picks, strict=True)])
            t_means, t_ses = t_sample.mean(axis=1), t_sample.std(axis=1, ddof=1) / np.sqrt(replicas)
            rho = np.array([_correlation(x, t) for x, t in zip(sample, t_sample, strict=True)])
            z_theta = rho * z + np.sqrt(1 - rho**2) * rng.standard_normal((draws, len(pools)))
            t_redrawn = t_means + t_ses * z_theta / scale
            t_draws = interpolate_at(xs, t_redrawn, u_draws)
            t_low, t_high = np.quantile(t_draws, [tail, 1 - tail], method="inverted_cdf")
            held["theta"] += bool(t_low <= theta_true <= t_high)
    result = {"location": held["location"] / datasets, "argmax": held["argmax"] / datasets}
    if thetas is not None:
        result["theta"] = held["theta"] / datasets
    return result


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    """The sample correlation of two replica series (0 if either is constant), as `Cell.draws` uses it."""
    if np.std(a) == 0 or np.std(b) == 0:
        return 0.0
    return float(np.corrcoef(a, b)[0, 1])
