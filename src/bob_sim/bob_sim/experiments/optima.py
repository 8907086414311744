"""Optima of curves: chosen on the grid's replicas, located with a bootstrap interval, valued on fresh replicas."""

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field
from typing import Generic, TypeVar

from bob_sim.experiments.claims import NEGLIGIBLE, Comparison, Findings, fmt, fmt_location
from bob_sim.experiments.figure import Cell, Data, along
from bob_sim.experiments.statistics import Draws, peak

P = TypeVar("P", bound=tuple)
C = TypeVar("C", bound=Hashable)


def _every(_: object) -> bool:
    return True


def best_per(cells: Mapping[P, Cell], curve: Callable[[P], C], where: Callable[[P], bool] = _every) -> dict[C, P]:
    """On each curve, the point of the largest mean Xi among those `where` accepts (the first on ties)."""
    chosen: dict[C, P] = {}
    for point, cell in cells.items():
        key = curve(point)
        if where(point) and (key not in chosen or cell.xi.value > cells[chosen[key]].xi.value):
            chosen[key] = point
    return chosen


@dataclass(frozen=True)
class Optimum(Generic[P]):
    """A curve's optimum: the chosen point, where the curve peaks, the balance there, and its two valuations."""

    point: P
    location: Draws  # where Xi peaks, with its bootstrap redraws
    balance: Draws  # Theta at the peak of Xi, its interval including the uncertainty of where the peak is
    chosen: Cell  # on the replicas that chose it: biased upward by the choice
    fresh: Cell  # on fresh replicas: the unbiased value


def best_of_each(curve: Callable[[P], C]) -> Callable[[Mapping[P, Cell]], list[P]]:
    """A figure's `held_out`: the best point of each curve."""
    return lambda cells: list(best_per(cells, curve).values())


@dataclass
class Optimised(Findings, Generic[C, P]):
    """A figure's findings with the optimum of each of its curves (for the plot)."""

    best: dict[C, Optimum[P]] = field(default_factory=dict)


def optima(
    data: Data[P],
    curve: Callable[[P], C],
    x: str,
    where: Callable[[P], bool] = lambda _: True,
) -> dict[C, Optimum[P]]:
    """The optimum of Xi along `x` on each curve (of the points `where` accepts), valued on fresh replicas; each
    curve's bootstrap is keyed by the curve."""
    found = {}
    for key, point in best_per(data.choice, curve, where).items():
        xs, cells = along(data.choice, x, **_fixed(point, x))
        if point not in data.fresh:
            raise ValueError(f"the chosen optimum {point} has no fresh replicas")
        location, balance = peak(xs, [c.xi for c in cells], repr(key), [c.theta for c in cells])
        found[key] = Optimum(point, location, balance, data.choice[point], data.fresh[point])
    return found


def _fixed(point: tuple, x: str) -> dict[str, object]:
    return {k: v for k, v in point._asdict().items() if k != x}


def interior(data: Data[P], curve: Callable[[P], C], x: str, label: Callable[[C], str]) -> list[Comparison]:
    """Tests of "each curve peaks inside its x range": the best interior point, valued on fresh replicas, beats
    both ends of the grid beyond a negligible difference."""
    tests = []
    for key, point in best_per(data.choice, curve, lambda p: _inside(data.choice, p, x)).items():
        xs, cells = along(data.choice, x, **_fixed(point, x))
        value, name = data.fresh[point].xi, f"{label(key)}: {x}={getattr(point, x)}"
        tests += [Comparison(value - cells[i].xi, NEGLIGIBLE, f"{name} vs {xs[i]}") for i in (0, -1)]
    return tests


def interior_points(cells: Mapping[P, Cell], curve: Callable[[P], C], x: str) -> list[P]:
    """The best interior point of each curve (held out for `interior`)."""
    return list(best_per(cells, curve, lambda p: _inside(cells, p, x)).values())


def _inside(cells: Mapping[P, Cell], point: tuple, x: str) -> bool:
    xs, _ = along(cells, x, **_fixed(point, x))
    return xs[0] < getattr(point, x) < xs[-1]


def row(optimum: Optimum) -> list[str]:
    """Table cells: the location, Xi on fresh and on the choosing replicas, Theta on fresh replicas and the balance."""
    return [fmt_location(optimum.location), fmt(optimum.fresh.xi), fmt(optimum.chosen.xi), fmt(optimum.fresh.theta),
            fmt(optimum.balance)]  # fmt: skip


HEADER = ["optimum [95% CI]", "Ξ there, fresh replicas", "Ξ there, choosing replicas", "Θ there, fresh replicas",
          "Θ at the optimum, location uncertain"]  # fmt: skip
