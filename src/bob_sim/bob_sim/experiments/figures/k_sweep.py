"""The paper's Figure 1: Xi(k) and Theta(k) of 50 BoB-0 and of 45 BoB-1 + 5 BoB-0 tracking J = 1, 2, 3 targets."""

import itertools
from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import optima, plots
from bob_sim.experiments.claims import (
    NEGLIGIBLE,
    Comparison,
    Verdict,
    claim,
    composition,
    decide,
    rising,
    table,
    within,
)
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Data, Figure, Settings, along, grid

# Full mode: every k up to 16, where the optima lie, then coarser up to N - 1 = 49 (26 values, not 49:
# the full run's cost on one machine); quick mode coarser still.
FULL_K = [*range(1, 17), 18, 20, 22, 25, 28, 32, 36, 40, 45, 49]
QUICK_K = [1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 25, 30, 40, 49]
SWARMS = [0, 45]  # fast agents of 50
TARGETS = [1, 2, 3]


class Point(NamedTuple):
    fast: int  # BoB-1 agents among the 50
    targets: int  # J
    k: int


class Curve(NamedTuple):
    fast: int
    targets: int


def curve(point: Point) -> Curve:
    return Curve(point.fast, point.targets)


def name(c: Curve) -> str:
    return f"{composition(c.fast)}, J={c.targets}"


def held_out(cells) -> list[Point]:
    """k* of every curve, and its best interior k (the same unless k* is an end of the grid)."""
    return [*optima.best_per(cells, curve).values(), *optima.interior_points(cells, curve, "k")]


Result = optima.Optimised[Curve, Point]


def check(data: Data[Point]) -> Result:
    best = optima.optima(data, curve, "k")
    result = Result(best=best)
    result.table = table(
        ["swarm", "J", *optima.HEADER],
        ([composition(c.fast), c.targets, *optima.row(o)] for c, o in best.items()),
    )
    fasts, counts = sorted({c.fast for c in best}), sorted({c.targets for c in best})
    star = {c: o.location for c, o in best.items()}
    result.claims.append(
        claim(
            "An optimum k* exists: Xi(k) peaks inside the k range, for both swarms and every J.",
            optima.interior(data, curve, "k", name),
        )
    )
    hom, het = fasts[0], fasts[-1]
    result.claims.append(
        claim(
            f"k* falls when fast agents replace slow ones ({composition(het)} vs {composition(hom)}).",
            [Comparison(star[Curve(hom, j)] - star[Curve(het, j)], label=f"J={j}") for j in counts],
            "; ".join(f"J={j}: k* {star[Curve(hom, j)].value:g} -> {star[Curve(het, j)].value:g}" for j in counts),
        )
    )
    result.claims.append(
        claim(
            "k* falls as the number of targets J grows.",
            [Comparison(star[Curve(f, counts[0])] - star[Curve(f, counts[-1])], label=composition(f)) for f in fasts],
            "; ".join(
                f"{composition(f)}: k* " + " -> ".join(f"{star[Curve(f, j)].value:g}" for j in counts) for f in fasts
            ),
        )
    )
    result.claims.append(
        claim(
            "The heterogeneous swarm tracks better than the homogeneous one at every k (no change of strategy needed).",
            [
                Comparison(a.xi - b.xi, NEGLIGIBLE, f"J={j} k={k}")
                for j in counts
                for k, a, b in _matched(data, "fast", het, hom, targets=j)
            ],
        )
    )
    result.claims.append(_xi_falls_with_j(data, fasts, counts))
    result.claims.append(
        claim(
            "Theta rises with k.",
            [test for c in best for test in _theta_rising(data, c)],
        )
    )
    result.claims.append(
        claim(
            "Theta rises with J, at every k.",
            [
                Comparison(b.theta - a.theta, NEGLIGIBLE, f"{composition(f)} k={k} J={j1}->{j2}")
                for f in fasts
                for j1, j2 in itertools.pairwise(counts)
                for k, a, b in _matched(data, "targets", j1, j2, fast=f)
            ],
        )
    )
    return result


def _theta_rising(data: Data[Point], c: Curve) -> list[Comparison]:
    ks, cells = along(data.choice, "k", **c._asdict())
    return rising([x.theta for x in cells], [f"k={k}" for k in ks], name(c))


def _xi_falls_with_j(data: Data[Point], fasts: list[int], counts: list[int]):
    """Xi(J) > Xi(J + 1) at every k above the random-encounter floor, which is named.

    The floor is the run of smallest k where Xi is the same for every J (within the negligible margin, by the
    two one-sided tests): agents there follow only the targets they or a neighbour or two happen to meet, so
    each target is covered by chance and independently of the others (Theta is then proportional to J).
    """
    tests, notes = [], []
    for f in fasts:
        steps: dict[int, list] = {}  # k -> (J, J + 1, Xi(J) - Xi(J + 1)), k ascending
        for j1, j2 in itertools.pairwise(counts):
            for k, a, b in _matched(data, "targets", j1, j2, fast=f):
                steps.setdefault(k, []).append((j1, j2, a.xi - b.xi))
        floor = list(itertools.takewhile(lambda k, steps=steps: _same(steps[k]), steps))
        tests += [
            Comparison(d, NEGLIGIBLE, f"{composition(f)} k={k} J={j1}->{j2}")
            for k, ks in steps.items()
            if k not in floor
            for j1, j2, d in ks
        ]
        notes.append(f"{composition(f)}: " + _floor_text(data, f, floor, counts))
    return claim("Xi falls as targets are added, at every k above the random-encounter floor.", tests, "; ".join(notes))


def _same(steps: list) -> bool:
    """Xi is the same for every J (each step within the negligible margin, by the two one-sided tests)."""
    return all(decide(within(d, NEGLIGIBLE)) is Verdict.SUPPORTED for _, _, d in steps)


def _floor_text(data: Data[Point], fast: int, floor: list[int], counts: list[int]) -> str:
    if not floor:
        return "no random-encounter floor on this grid"
    cells = [data.choice[Point(fast, j, floor[0])] for j in counts]
    xi = ", ".join(f"{c.xi.value:.3f}" for c in cells)
    per_target = ", ".join(f"{c.theta.value / j:.3f}" for c, j in zip(cells, counts, strict=True))
    return (
        f"random-encounter floor k <= {floor[-1]} (at k = {floor[0]}: Xi {xi} for J = {counts}, Theta / J {per_target})"
    )


def _matched(data: Data[Point], key: str, a: int, b: int, **fixed: int):
    """(k, cell at key=a, cell at key=b) at every k both curves have."""
    xs_a, cells_a = along(data.choice, "k", **fixed, **{key: a})
    other = dict(zip(*along(data.choice, "k", **fixed, **{key: b}), strict=True))
    return [(k, cell, other[k]) for k, cell in zip(xs_a, cells_a, strict=True) if k in other]


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    figure, (theta_ax, xi_ax, tx_ax) = plots.canvas(3, title)
    counts = sorted({c.targets for c in result.best})
    for c, best in result.best.items():
        colour, style = plots.COLOURS[counts.index(c.targets)], "-" if c.fast else "--"
        ks, cells = along(data.choice, "k", **c._asdict())
        xi, theta = [x.xi for x in cells], [x.theta for x in cells]
        plots.band(xi_ax, ks, xi, color=colour, linestyle=style, label=name(c))
        plots.band(theta_ax, ks, theta, color=colour, linestyle=style)
        plots.star(xi_ax, best.point.k, best.chosen.xi.value, colour)
        plots.fresh(xi_ax, best.point.k, best.fresh.xi, colour)
        plots.theta_xi(tx_ax, theta, xi, color=colour, linestyle=style)
    xi_ax.set(xlabel=plots.K, ylabel=plots.XI, title=plots.FRESH_NOTE)
    xi_ax.title.set_fontsize(7)
    theta_ax.set(xlabel=plots.K, ylabel=plots.THETA)
    tx_ax.set(xlabel=plots.THETA, ylabel=plots.XI, title="Θ-Ξ (k grows along each curve)")
    xi_ax.legend(fontsize=7)
    plots.save(figure, path)


FIGURE = Figure(
    name="k-sweep",
    title="Connectivity k: 50 BoB-0 vs 45 BoB-1 + 5 BoB-0, J = 1, 2, 3 targets",
    point=Point,
    keys=("fleet.fast", "targets.count", "fleet.k"),
    fixed={"agent.t_mem": 20},
    full=Settings(PAPER_STEPS, tuple(grid(Point, SWARMS, TARGETS, FULL_K))),
    quick=Settings(QUICK_STEPS, tuple(grid(Point, SWARMS, TARGETS, QUICK_K))),
    check=check,
    plot=plot,
    held_out=held_out,
)
