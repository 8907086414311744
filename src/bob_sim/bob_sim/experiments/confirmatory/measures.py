"""The confirmatory run's cells, and the relative effects its tests are built from.

A cell is one configuration's replicas. Cells are found by their configuration (the full scenario, the run's
seed aside), so a claim reads the same runs whichever family ran them, and the same code reads the exploratory
rows (seed 0) to show what the pre-registered estimands say on them.

Uncertainty comes in two forms, as in the exploratory report: a log ratio of two means is an `Estimate` (the
delta method with Welch-Satterthwaite degrees of freedom), and anything non-linear in the means (a peak, a
crossing, a largest fall) is `Draws` from a parametric bootstrap. The bootstrap redraws each cell's (Xi, Theta)
means together, from a bivariate Student t with the replicas' correlation, on a stream keyed by the cell: a cell
used by two quantities has the same redraws in both.
"""

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from bob_sim.experiments.figure import PAPER_STEPS
from bob_sim.experiments.lost import FLOOR, LOST_SHARE
from bob_sim.experiments.statistics import BOOTSTRAP_SEED, DRAWS, Draws, Estimate, estimate
from bob_sim.scenario.loading import apply_overrides, read_config
from bob_sim.scenario.model import scenario_from_dict


def config_key(config: Mapping) -> str:
    """A configuration's identity: the full scenario with its run section reduced to the steps (seed, replicas and
    the metric window belong to the campaign, not to the point)."""
    reduced = {**config, "run": {"steps": config["run"]["steps"]}}
    return json.dumps(reduced, sort_keys=True)


def config_of(scenario: str, overrides: Mapping[str, object]) -> dict:
    """The full, validated configuration of a preset with overrides."""
    return scenario_from_dict(apply_overrides(read_config(scenario), dict(overrides))).to_dict()


@dataclass(frozen=True)
class Cell:
    """One configuration's replica values (one per replica number)."""

    key: str
    xi_values: np.ndarray
    theta_values: np.ndarray

    @property
    def replicas(self) -> int:
        return int(self.xi_values.size)

    @cached_property
    def xi(self) -> Estimate:
        return estimate(self.xi_values)

    @cached_property
    def theta(self) -> Estimate:
        return estimate(self.theta_values)

    @cached_property
    def draws(self) -> tuple[np.ndarray, np.ndarray]:
        """DRAWS redraws of (mean Xi, mean Theta): mean + SE * t(n - 1), the two t draws correlated as the
        replicas are, from a stream keyed by the configuration."""
        n = self.replicas
        correlation = 0.0
        if np.std(self.xi_values) > 0 and np.std(self.theta_values) > 0:
            correlation = float(np.corrcoef(self.xi_values, self.theta_values)[0, 1])
        rng = np.random.default_rng([BOOTSTRAP_SEED, *self.key.encode()])
        z = rng.standard_normal((2, DRAWS))
        z[1] = correlation * z[0] + math.sqrt(max(0.0, 1 - correlation**2)) * z[1]
        scale = np.sqrt(rng.chisquare(n - 1, DRAWS) / (n - 1))
        return self.xi.value + self.xi.se * z[0] / scale, self.theta.value + self.theta.se * z[1] / scale


@dataclass
class Pool:
    """The cells of a set of rows, by configuration; each replica number of a configuration counted once."""

    cells: dict[str, Cell] = field(default_factory=dict)
    scenario: str = "evasive"
    steps: int = PAPER_STEPS

    @classmethod
    def of(cls, rows: Iterable[Mapping], lost: bool = False, steps: int = PAPER_STEPS) -> "Pool":
        """The cells of rows carrying their full configuration (`config`), runs of `steps` steps: without their
        lost runs (the primary estimand), or with `lost` all of them."""
        cells = {}
        for key, members in by_configuration(rows).items():
            kept = members if lost else [r for r in members if not is_lost(r, members)]
            cells[key] = Cell(key, np.array([r["xi"] for r in kept]), np.array([r["theta"] for r in kept]))
        return cls(cells, steps=steps)

    def key(self, overrides: Mapping[str, object]) -> str:
        """The configuration key of the scenario with these overrides, at the pool's steps."""
        return config_key(config_of(self.scenario, {**overrides, "run.steps": self.steps}))

    def cell(self, overrides: Mapping[str, object]) -> Cell:
        """The cell of the scenario with these overrides, at the pool's steps (KeyError naming it if none)."""
        key = self.key(overrides)
        if key not in self.cells:
            raise KeyError(f"no rows for {dict(overrides)}")
        return self.cells[key]


def by_configuration(rows: Iterable[Mapping]) -> dict[str, list[Mapping]]:
    """The rows by configuration, each replica number once, in replica order."""
    groups: dict[str, dict[int, Mapping]] = {}
    for row in rows:
        groups.setdefault(config_key(row["config"]), {})[row["replica"]] = row
    return {key: [replicas[r] for r in sorted(replicas)] for key, replicas in groups.items()}


def is_lost(row: Mapping, members: Sequence[Mapping]) -> bool:
    """Whether a run lost its target: Xi below LOST_SHARE of the median of its configuration's runs, where that
    median is above the random-encounter FLOOR (the report's rule, `bob_sim.experiments.lost`)."""
    median = float(np.median([r["xi"] for r in members]))
    return median >= FLOOR and row["xi"] < LOST_SHARE * median


def log_estimate(value: Estimate) -> Estimate:
    """log of a positive mean, by the delta method."""
    if value.value <= 0:
        raise ValueError(f"log of a non-positive mean {value.value}")
    return Estimate(math.log(value.value), value.se / value.value, value.df)


def log_ratio(a: Estimate, b: Estimate) -> Estimate:
    """log(a / b) of two independent means: the relative difference (0.02 is 2%)."""
    return log_estimate(a) - log_estimate(b)


def log_draws(values: Draws) -> Draws:
    """log of a positive quantity on its value and every redraw (redraws at or below 0 become -inf)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        draws = np.where(values.draws > 0, np.log(np.where(values.draws > 0, values.draws, 1.0)), -np.inf)
    return Draws(math.log(values.value) if values.value > 0 else -math.inf, draws)


def mean_draws(cell: Cell, metric: str) -> Draws:
    """A cell's mean Xi or Theta with its bootstrap redraws."""
    xi, theta = cell.draws
    return Draws(getattr(cell, metric).value, xi if metric == "xi" else theta)


def largest_fall(values: Sequence[Draws]) -> Draws:
    """The largest relative fall along a sequence: max over i < j of log(v_i / v_j) (negative when the sequence
    rises at every pair), on the values and on every redraw."""
    if len(values) < 2:
        raise ValueError("a fall needs at least two values")
    logs = [log_draws(v) for v in values]

    def fall(series: np.ndarray) -> np.ndarray:  # (..., n) -> (...)
        before = np.maximum.accumulate(series[..., :-1], axis=-1)
        return np.max(before - series[..., 1:], axis=-1)

    value = float(fall(np.array([v.value for v in logs])))
    return Draws(value, fall(np.stack([v.draws for v in logs], axis=-1)))
