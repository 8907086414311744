"""What more replicas would decide: a figure's check run again on its data with every point's replicas multiplied,
their means and spread kept as measured.

A claim left undecided is either one that more replicas settle soon, or one whose measured difference sits at its
tolerance, where no affordable number of replicas settles it. The projection tells the two apart: at `factor`
times the replicas, every mean keeps its value, its standard error shrinks by sqrt(factor), and its degrees of
freedom grow to factor * n - 1. It is a planning figure, not a verdict: new replicas move the means (most where a
lost run sits, docs/LOST-RUNS.md), and the verdict stays the one the measured replicas give.
Nothing here runs a simulation or touches a file.
"""

import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import replace
from typing import TypeVar

from bob_sim.experiments.claims import Findings, Verdict
from bob_sim.experiments.figure import Cell, Data
from bob_sim.experiments.statistics import Estimate

FACTORS = (2, 4, 8, 16, 32)  # the multiples of the replicas tried, in order; beyond 32x no sweep here is affordable

P = TypeVar("P", bound=tuple)


def multiplied(cell: Cell, factor: int) -> Cell:
    """The cell as `factor` times its replicas would give it, if their mean and spread stayed as measured."""
    return with_replicas(cell, cell.replicas * factor)


def with_replicas(cell: Cell, replicas: int) -> Cell:
    """The cell as `replicas` replicas in all would give it (a cell with as many already stays as it is)."""
    if replicas <= cell.replicas:
        return cell
    shrink = math.sqrt(cell.replicas / replicas)
    return Cell(_grown(cell.xi, shrink, replicas), _grown(cell.theta, shrink, replicas), replicas)


def _grown(value: Estimate, shrink: float, replicas: int) -> Estimate:
    return Estimate(value.value, value.se * shrink, replicas - 1.0)


def projected(data: Data[P], factor: int) -> Data[P]:
    """The data with every cell, grid and fresh, at `factor` times its replicas."""
    return Data(_each(data.choice, factor), _each(data.fresh, factor))


def _each(cells: Mapping[P, Cell], factor: int) -> dict[P, Cell]:
    return {point: multiplied(cell, factor) for point, cell in cells.items()}


def at_points(data: Data[P], points: Collection[P], replicas: int, fresh: bool = False) -> Data[P]:
    """The data with the grid cells at `points` (with `fresh`, the fresh ones) at `replicas` replicas in all (`--at`,
    `--at-replicas`, `--at-fresh`); the other cells as measured."""
    choice, valued = dict(data.choice), dict(data.fresh)
    cells = valued if fresh else choice
    cells.update({point: with_replicas(cells[point], replicas) for point in points if point in cells})
    return Data(choice, valued)


def with_projections(found: Findings, data: Data[P], check: Callable[[Data[P]], Findings]) -> Findings:
    """The findings with each undecided claim's numbers telling at which multiple of the replicas (FACTORS) its
    verdict would be reached, and which, or that it would not be by the largest."""
    open_claims = {i for i, c in enumerate(found.claims) if c.verdict is Verdict.UNDECIDED}
    reached: dict[int, str] = {}
    for factor in FACTORS:
        if not open_claims:
            break
        claims = check(projected(data, factor)).claims
        for i in sorted(open_claims):
            if claims[i].verdict is not Verdict.UNDECIDED:
                reached[i] = f"{claims[i].verdict} at {factor}x the replicas"
                open_claims.discard(i)
    for i in open_claims:
        reached[i] = f"still undecided at {FACTORS[-1]}x the replicas"
    claims = [
        replace(c, numbers=f"{c.numbers}; same means and spread: {reached[i]}") if i in reached else c
        for i, c in enumerate(found.claims)
    ]
    return replace(found, claims=claims)
