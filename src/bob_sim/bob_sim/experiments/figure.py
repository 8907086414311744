"""The contract of one figure of `bob-sim reproduce`, and the tables its check reads.

A figure is one module under `experiments/figures/` holding a `Figure`: the parameters it fixes, a typed
point (a NamedTuple whose fields name the grid's axes, each mapped to its configuration key), full and
quick settings, the cells it holds out, its claim check and its plot.

Choosing and valuing are kept apart. A figure's check chooses its optima (k*, the best t_mem, the best
split-k cells) on the grid's replicas 0..R-1; `held_out` names the cells so chosen (and any cell the
figure wants valued anyway), and those cells run again on `fresh` new replicas, numbered from FRESH_FIRST
and so drawn from different random keys. The check values each chosen cell on those fresh replicas only,
which removes the upward bias of taking the best of many noisy cells.
"""

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Generic, TypeVar

from bob_sim.experiments.claims import Findings
from bob_sim.experiments.statistics import Estimate, estimate

PAPER_STEPS = 400_000
QUICK_STEPS = 25_000
REPLICAS = 3  # replicas of every grid point, in both modes
FRESH = 10  # fresh replicas of every held-out cell, in both modes
FRESH_FIRST = 1000  # the first fresh replica index: far above any grid replica, so the keys never meet

P = TypeVar("P", bound=tuple)
F = TypeVar("F", bound=Findings)


@dataclass(frozen=True)
class Cell:
    """One grid point's replicas, as estimates of the mean Xi and Theta."""

    xi: Estimate
    theta: Estimate
    replicas: int


@dataclass(frozen=True)
class Data(Generic[P]):
    """What a check reads: the grid's cells (chosen on) and the held-out cells on fresh replicas (valued on)."""

    choice: Mapping[P, Cell]
    fresh: Mapping[P, Cell] = field(default_factory=dict)


@dataclass(frozen=True)
class Settings(Generic[P]):
    """How long each run is, the replicas of each grid point, the grid, and the fresh replicas of held-out cells."""

    steps: int
    grid: tuple[P, ...]
    replicas: int = REPLICAS
    fresh: int = FRESH

    def __post_init__(self) -> None:
        if self.replicas < 2 or self.fresh < 2 or len(set(self.grid)) != len(self.grid):
            raise ValueError("settings need >= 2 replicas, >= 2 fresh replicas and a grid without repeats")


@dataclass(frozen=True)
class Figure(Generic[P, F]):
    """One figure: what it fixes and varies, how it is run in each mode, and how it is judged and drawn."""

    name: str
    title: str
    point: type[P]
    keys: tuple[str, ...]  # the configuration key of each field of `point`, in field order
    fixed: Mapping[str, object]
    full: Settings[P]
    quick: Settings[P]
    check: Callable[[Data[P]], F]
    plot: Callable[[Data[P], F, str, Path], None]
    held_out: Callable[[Mapping[P, Cell]], Sequence[P]]
    scenario: str = "evasive"

    def __post_init__(self) -> None:
        fields = getattr(self.point, "_fields", ())
        if len(fields) != len(self.keys):
            raise ValueError(f"{self.name}: one configuration key per field of {self.point.__name__}")

    def settings(self, quick: bool) -> Settings[P]:
        return self.quick if quick else self.full

    def with_replicas(self, replicas: int) -> "Figure[P, F]":
        """The same figure with `replicas` replicas of every grid point in both modes (bob-sim reproduce --replicas)."""
        return replace(self, full=replace(self.full, replicas=replicas), quick=replace(self.quick, replicas=replicas))

    def held(self, cells: Mapping[P, Cell]) -> tuple[P, ...]:
        """The cells `held_out` names, each once (a cell held out for two reasons is valued on one set of fresh
        replicas)."""
        return distinct(self.held_out(cells))

    def overrides(self, point: P) -> dict[str, object]:
        """The configuration overrides of one point."""
        return dict(zip(self.keys, point, strict=True))

    def _runs_by_point(self, rows: Iterable[Mapping]) -> dict[P, list[Mapping]]:
        """The rows grouped by point in first-seen order, replicas in replica order; a replica met twice (the same
        run, in two sweeps of the figure) is kept once."""
        groups: dict[P, dict[int, Mapping]] = {}
        for row in rows:
            groups.setdefault(self.point(*(row[k] for k in self.keys)), {})[row["replica"]] = row
        return {point: [replicas[r] for r in sorted(replicas)] for point, replicas in groups.items()}

    def distinct_runs(self, rows: Iterable[Mapping]) -> list[Mapping]:
        """The rows with a replica met twice kept once, in the order of `_runs_by_point`."""
        return [row for members in self._runs_by_point(rows).values() for row in members]

    def table(self, rows: Iterable[Mapping]) -> dict[P, Cell]:
        """The sweep's distinct runs grouped by point (replicas in replica order), in first-seen order."""
        cells = {}
        for point, members in self._runs_by_point(rows).items():
            xi, theta = estimate([r["xi"] for r in members]), estimate([r["theta"] for r in members])
            cells[point] = Cell(xi, theta, len(members))
        return cells

    def where(self, axes: Sequence[tuple[str, Sequence[object]]], points: Iterable[P]) -> list[P]:
        """The points whose value on each (configuration key, values) axis is among the values."""
        return [p for p in points if all(self.overrides(p)[k] in values for k, values in axes)]

    def at(self, rows: Iterable[Mapping], points: Iterable[P]) -> list[Mapping]:
        """The rows of the given points (the fresh rows of the held-out cells, say)."""
        wanted = set(points)
        return [row for row in rows if self.point(*(row[k] for k in self.keys)) in wanted]

    def data(self, grid_rows: Iterable[Mapping], fresh_rows: Iterable[Mapping]) -> Data[P]:
        """The grid's cells, and the fresh replicas of the cells they hold out (fresh rows elsewhere are left out)."""
        choice = self.table(grid_rows)
        return Data(choice, self.table(self.at(fresh_rows, self.held(choice))))

    def runs(self, quick: bool) -> tuple[int, int]:
        """(grid runs, fresh runs) of a mode, counting one held-out cell per selection (none coinciding)."""
        settings = self.settings(quick)
        flat = Cell(Estimate(0.0, 0.0, 2.0), Estimate(0.0, 0.0, 2.0), settings.replicas)
        held = self.held(dict.fromkeys(settings.grid, flat))
        return len(settings.grid) * settings.replicas, len(held) * settings.fresh


def grid(point: Callable[..., P], *axes: Iterable[object]) -> list[P]:
    """Every combination of the axes' values as points, the first axis slowest."""
    return [point(*values) for values in itertools.product(*axes)]


def along(cells: Mapping[P, Cell], x: str, **fixed: object) -> tuple[list, list[Cell]]:
    """One curve: (x values ascending, their cells) of the points whose other fields equal `fixed`."""
    chosen = [(getattr(p, x), c) for p, c in cells.items() if all(getattr(p, k) == v for k, v in fixed.items())]
    chosen.sort(key=lambda pair: pair[0])
    return [x for x, _ in chosen], [c for _, c in chosen]


def distinct(points: Iterable[P]) -> tuple[P, ...]:
    """The points without repeats, in first-seen order."""
    return tuple(dict.fromkeys(points))
