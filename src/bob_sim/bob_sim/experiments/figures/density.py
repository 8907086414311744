"""The paper's density figure: 50 BoB-0 vs 40 and 30 agents (10 BoB-1 among them, the paper does not give the
split), k = 14, over the paper's arena range 4 <= L <= 445.

The phases are read from where Xi crosses two levels along log density: below LOW_XI the swarm cannot track,
from SATURATED on the target is tracked constantly. The arenas are log-spaced so that successive densities
differ by less than a factor of 1.5, which places each boundary between two grid points that close.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bob_sim.experiments import plots
from bob_sim.experiments.claims import SAME, Comparison, Findings, claim, composition, table, within
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Cell, Data, Figure, Settings, grid
from bob_sim.experiments.statistics import Draws, crossing, interpolate

SWARMS = [(50, 0), (40, 10), (30, 10)]  # (agents, of which fast); the first is the reference
LOW_XI, SATURATED = 0.1, 0.99
PAPER_LOW, PAPER_HIGH = 3e-2, 1.0  # agents per unit area
FACTOR = 2.0  # a boundary agrees with the paper's within this factor
ARENAS = [round(float(v), 2) for v in np.geomspace(4.0, 445.0, 25)]  # density ratio 1.48 between neighbours


class Point(NamedTuple):
    agents: int
    fast: int
    arena: float


class Swarm(NamedTuple):
    agents: int
    fast: int


def density(point: Point) -> float:
    """Agents per unit area, N / L^2."""
    return point.agents / point.arena**2


def curve(data: Data[Point], swarm: Swarm) -> tuple[list[float], list[Cell]]:
    """(densities ascending, cells) of one swarm."""
    chosen = sorted((density(p), c) for p, c in data.choice.items() if Swarm(p.agents, p.fast) == swarm)
    return [d for d, _ in chosen], [c for _, c in chosen]


def by_arena(data: Data[Point], swarm: Swarm) -> dict[float, Cell]:
    """One swarm's cells by arena side."""
    return {p.arena: c for p, c in data.choice.items() if Swarm(p.agents, p.fast) == swarm}


@dataclass
class Result(Findings):
    boundaries: dict[Swarm, tuple[Draws, Draws]] = field(default_factory=dict)


def check(data: Data[Point]) -> Result:
    swarms = sorted({Swarm(p.agents, p.fast) for p in data.choice}, reverse=True)
    result = Result()
    for swarm in swarms:
        densities, cells = curve(data, swarm)
        xi = [c.xi for c in cells]
        low, high = (crossing(densities, xi, level, repr(swarm)) for level in (LOW_XI, SATURATED))
        result.boundaries[swarm] = (low, high)
    result.table = table(
        ["swarm", f"low-phase boundary (Ξ = {LOW_XI:g}) [95% CI]", f"saturation boundary (Ξ = {SATURATED:g}) [95% CI]"],
        ([composition(s.fast, s.agents), *(_density(b) for b in result.boundaries[s])] for s in swarms),
    )
    reference = swarms[0]
    densities, cells = curve(data, reference)
    low, high = result.boundaries[reference]
    name = composition(reference.fast, reference.agents)
    result.claims += [
        claim(
            f"A low phase: below about {PAPER_LOW:g} agents per unit area the swarm cannot track (Xi < {LOW_XI:g}).",
            [
                Comparison(LOW_XI - c.xi, label=f"{d:.3g}")
                for d, c in zip(densities, cells, strict=True)
                if d < PAPER_LOW
            ],
            f"{name}, at the densities below {PAPER_LOW:g}",
        ),
        _agrees("low-phase", low, PAPER_LOW, name),
        claim(
            f"A saturated phase: above about {PAPER_HIGH:g} agent per unit area the target is tracked constantly "
            f"(Xi >= {SATURATED:g}).",
            [
                Comparison(c.xi - SATURATED, label=f"{d:.3g}")
                for d, c in zip(densities, cells, strict=True)
                if d > PAPER_HIGH
            ],
            f"{name}, at the densities above {PAPER_HIGH:g}",
        ),
        _agrees("saturation", high, PAPER_HIGH, name),
    ]
    transition = [(d, c) for d, c in zip(densities, cells, strict=True) if low.value <= d <= high.value]
    span = f"{name}'s transition: {len(transition)} densities from {_value(low.value)} to {_value(high.value)}"
    same_arena, same_density = [], []
    ours = by_arena(data, reference)
    for swarm in swarms[1:]:
        label, theirs = composition(swarm.fast, swarm.agents), by_arena(data, swarm)
        same_arena += [
            Comparison(theirs[arena].xi - cell.xi + SAME, label=f"{label} L={arena:g}")
            for arena, cell in ours.items()
            if arena in theirs and low.value <= reference.agents / arena**2 <= high.value
        ]
        xs, cells_there = curve(data, swarm)
        same_density += [
            Comparison(interpolate(xs, [c.xi for c in cells_there], d) - cell.xi + SAME, label=f"{label} at {d:.3g}")
            for d, cell in transition
            if xs[0] <= d <= xs[-1]
        ]
    result.claims += [
        claim(
            f"In the transition, the smaller swarms with BoB-1 match or exceed {name} in the same arena "
            f"(Xi no more than {SAME:g} lower).",
            same_arena,
            span,
        ),
        claim(
            f"... and at the same density (Xi interpolated in log density; no more than {SAME:g} lower).",
            same_density,
            span,
        ),
    ]
    return result


def _agrees(kind: str, boundary: Draws, paper: float, name: str):
    with np.errstate(divide="ignore"):  # a boundary below the grid (0) is a ratio of -inf
        ratio = boundary.map(lambda b: np.log(b / paper))
    return claim(
        f"The {kind} boundary is at about {paper:g} agents per unit area (within a factor of {FACTOR:g}).",
        within(ratio, math.log(FACTOR), kind),
        f"{name}: {_density(boundary)}",
    )


def _value(value: float) -> str:
    return {0.0: "below the grid", math.inf: "above the grid"}.get(value, f"{value:.3g}")


def _density(boundary: Draws) -> str:
    low, high = boundary.interval()
    return f"{_value(boundary.value)} [{_value(low)}, {_value(high)}]"


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    figure, (xi_ax, theta_ax) = plots.canvas(2, title)
    for index, (swarm, bounds) in enumerate(result.boundaries.items()):
        densities, cells = curve(data, swarm)
        colour, label = plots.COLOURS[index], composition(swarm.fast, swarm.agents)
        plots.band(xi_ax, densities, [c.xi for c in cells], color=colour, label=label)
        plots.band(theta_ax, densities, [c.theta for c in cells], color=colour, label=label)
        for boundary in bounds:
            if 0 < boundary.value < math.inf:
                xi_ax.axvline(boundary.value, color=colour, linewidth=0.8, linestyle=":")
    for level in (LOW_XI, SATURATED):
        xi_ax.axhline(level, color="grey", linewidth=0.8, linestyle="--")
    for ax, label in ((xi_ax, plots.XI), (theta_ax, plots.THETA)):
        ax.set_xscale("log")
        ax.set(xlabel="density N / L² (agents per unit area)", ylabel=label)
        for paper in (PAPER_LOW, PAPER_HIGH):
            ax.axvline(paper, color="grey", linewidth=1.5, alpha=0.5)
    xi_ax.set_title(f"dotted: Ξ = {LOW_XI:g} and {SATURATED:g} crossings; grey: the paper's boundaries", fontsize=8)
    xi_ax.legend(fontsize=8)
    plots.save(figure, path)


def points(arenas: list[float]) -> tuple[Point, ...]:
    return tuple(p for agents, fast in SWARMS for p in grid(Point, [agents], [fast], arenas))


FIGURE = Figure(
    name="density",
    title="Density: 50 BoB-0 vs 40 and 30 agents (10 BoB-1 among them), k = 14, 4 <= L <= 445",
    point=Point,
    keys=("fleet.agents", "fleet.fast", "world.arena"),
    fixed={"fleet.k": 14, "agent.t_mem": 20},
    full=Settings(PAPER_STEPS, points(ARENAS)),
    quick=Settings(QUICK_STEPS, points(ARENAS)),
    check=check,
    plot=plot,
    held_out=lambda cells: [],
)
