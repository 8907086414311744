"""The six experiments of the seed paper (MODEL.md section 8) as declarative sweep definitions.

Each experiment names the parameters it fixes, the grid keys it varies, and two settings: `full`
(the paper: 400,000 steps per point, fine grids) and `quick` (fewer steps, coarser grids and fewer
replicas, sized so that all six finish within 20 minutes on a 2-core machine). Grids the paper does
not state (compositions of the Xi(k) curves, the split-k grid, the density sampling, the speeds of the
memory x speed study) are this module's choice and are named in the report.
"""

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bob_interfaces.validation import ParameterError

PAPER_STEPS = 400_000
FULL_REPLICAS = 3
QUICK_STEPS = 25_000
QUICK_REPLICAS = 3


@dataclass(frozen=True)
class Settings:
    """How long each run is, how many replicas each point has, and the grid points."""

    steps: int
    replicas: int
    points: tuple[dict[str, object], ...]


@dataclass(frozen=True)
class Experiment:
    """One figure of the paper: fixed overrides, the keys its points vary, full and quick settings."""

    name: str
    title: str
    keys: tuple[str, ...]
    full: Settings
    quick: Settings
    overrides: dict[str, object] = field(default_factory=dict)
    scenario: str = "evasive"

    def settings(self, quick: bool) -> Settings:
        return self.quick if quick else self.full


def product(keys: Sequence[str], *axes: Sequence[object]) -> list[dict[str, object]]:
    """Every combination of the axes' values as points keyed by `keys`, the first axis slowest."""
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*axes)]


def unique(points: Sequence[dict[str, object]]) -> tuple[dict[str, object], ...]:
    """The points without repeats, in first-seen order."""
    seen, kept = set(), []
    for point in points:
        marker = tuple(sorted(point.items()))
        if marker not in seen:
            seen.add(marker)
            kept.append(point)
    return tuple(kept)


def arenas(count: int, low: float = 4.0, high: float = 445.0) -> list[float]:
    """`count` log-spaced arena sides from `low` to `high` (rounded to 0.01)."""
    return [round(float(v), 2) for v in np.geomspace(low, high, count)]


ALL_K = list(range(1, 50))
QUICK_K = [1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 25, 30, 40, 49]
COMPOSITIONS = [0, 15, 30, 45]  # fast agents of 50 in the Xi(k)-per-composition curves
QUICK_MEMORY = [0, 1, 2, 3, 5, 8, 12, 16, 20, 25, 30, 40, 50]
SPEEDS = [0.1, 0.15, 0.2, 0.26]  # homogeneous v_max of the memory x speed study
QUICK_SPEED_MEMORY = [0, 1, 2, 5, 10, 20, 30, 50]
DENSITY_SWARMS = [(50, 0), (40, 10), (30, 10)]  # (agents, of which fast)
FULL_SPLIT_K = list(range(2, 25, 2))
QUICK_SPLIT_K = [2, 6, 10, 14, 18, 24]


def _proportion_points(fast: Sequence[int], ks: Sequence[int]) -> tuple[dict[str, object], ...]:
    keys = ("fleet.fast", "fleet.k")
    return unique(product(keys, fast, [12]) + product(keys, COMPOSITIONS, ks))


def _density_points(count: int) -> tuple[dict[str, object], ...]:
    keys = ("fleet.agents", "fleet.fast", "world.arena")
    return tuple(p for n, f in DENSITY_SWARMS for p in product(keys, [n], [f], arenas(count)))


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment(
        name="k-sweep",
        title="Connectivity k: 50 BoB-0 vs 45 BoB-1 + 5 BoB-0, J = 1, 2, 3 targets",
        keys=("fleet.fast", "targets.count", "fleet.k"),
        overrides={"agent.t_mem": 20},
        full=Settings(
            PAPER_STEPS,
            FULL_REPLICAS,
            tuple(product(("fleet.fast", "targets.count", "fleet.k"), [0, 45], [1, 2, 3], ALL_K)),
        ),
        quick=Settings(
            QUICK_STEPS,
            QUICK_REPLICAS,
            tuple(product(("fleet.fast", "targets.count", "fleet.k"), [0, 45], [1, 2, 3], QUICK_K)),
        ),
    ),
    Experiment(
        name="memory",
        title="Memory length t_mem: 15 BoB-1 + 35 BoB-0 vs 50 BoB-0, k = 14, J = 1",
        keys=("fleet.fast", "agent.t_mem"),
        overrides={"fleet.k": 14},
        full=Settings(PAPER_STEPS, FULL_REPLICAS, tuple(product(("fleet.fast", "agent.t_mem"), [0, 15], range(51)))),
        quick=Settings(
            QUICK_STEPS, QUICK_REPLICAS, tuple(product(("fleet.fast", "agent.t_mem"), [0, 15], QUICK_MEMORY))
        ),
    ),
    Experiment(
        name="fast-proportion",
        title="Fast proportion: 0..50 BoB-1 of 50 at k = 12, and Xi(k) per composition, t_mem = 20",
        keys=("fleet.fast", "fleet.k"),
        overrides={"agent.t_mem": 20},
        full=Settings(PAPER_STEPS, FULL_REPLICAS, _proportion_points(range(51), ALL_K)),
        quick=Settings(QUICK_STEPS, QUICK_REPLICAS, _proportion_points(range(0, 51, 5), QUICK_K[1:-1])),
    ),
    Experiment(
        name="density",
        title="Density: 50 BoB-0 vs 40 and 30 agents (10 BoB-1 among them), k = 14, 4 <= L <= 445",
        keys=("fleet.agents", "fleet.fast", "world.arena"),
        overrides={"fleet.k": 14, "agent.t_mem": 20},
        full=Settings(PAPER_STEPS, FULL_REPLICAS, _density_points(20)),
        quick=Settings(QUICK_STEPS, QUICK_REPLICAS, _density_points(10)),
    ),
    Experiment(
        name="memory-speed",
        title="Memory x speed: homogeneous swarms of several v_max, k = 14, v_o = 0.3",
        keys=("fleet.v_slow", "agent.t_mem"),
        overrides={"fleet.fast": 0, "fleet.k": 14, "targets.speed": 0.3},
        full=Settings(PAPER_STEPS, FULL_REPLICAS, tuple(product(("fleet.v_slow", "agent.t_mem"), SPEEDS, range(51)))),
        quick=Settings(
            QUICK_STEPS, QUICK_REPLICAS, tuple(product(("fleet.v_slow", "agent.t_mem"), SPEEDS, QUICK_SPEED_MEMORY))
        ),
    ),
    Experiment(
        name="split-k",
        title="Split k: 30 BoB-0 with k_s and 10 BoB-1 with k_f, J = 1, t_mem = 20",
        keys=("fleet.k", "fleet.k_fast"),
        overrides={"fleet.agents": 40, "fleet.fast": 10, "agent.t_mem": 20},
        full=Settings(
            PAPER_STEPS, FULL_REPLICAS, tuple(product(("fleet.k", "fleet.k_fast"), FULL_SPLIT_K, FULL_SPLIT_K))
        ),
        quick=Settings(
            QUICK_STEPS, QUICK_REPLICAS, tuple(product(("fleet.k", "fleet.k_fast"), QUICK_SPLIT_K, QUICK_SPLIT_K))
        ),
    ),
)

NAMES = tuple(e.name for e in EXPERIMENTS)


def experiments(selection: str) -> list[Experiment]:
    """The experiment named `selection`, or all six for 'all'."""
    if selection == "all":
        return list(EXPERIMENTS)
    for experiment in EXPERIMENTS:
        if experiment.name == selection:
            return [experiment]
    raise ParameterError("--figure", selection, "one of " + ", ".join([*NAMES, "all"]))
