"""The paper's fast-proportion figures: Xi and Theta as BoB-1 replace BoB-0 at k = 12, and Xi(k) per composition
with its optimum k* and the engagement ratio there (the paper's Theta-Xi plot per composition), t_mem = 20."""

from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import optima, plots
from bob_sim.experiments.claims import Comparison, claim, composition, fmt, rising, table
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Data, Figure, Settings, along, distinct, grid
from bob_sim.experiments.figures.k_sweep import FULL_K, QUICK_K

LINE_K = 12  # the k of the Xi, Theta vs fast-agents line
COMPOSITIONS = [0, 15, 30, 45]  # fast agents of 50 in the Xi(k) curves


class Point(NamedTuple):
    fast: int
    k: int


def curve(point: Point) -> int:
    return point.fast


def compositions(cells) -> set[int]:
    """The numbers of fast agents that have a Xi(k) curve (more than one k)."""
    counts: dict[int, int] = {}
    for p in cells:
        counts[p.fast] = counts.get(p.fast, 0) + 1
    return {f for f, n in counts.items() if n > 1}


def held_out(cells) -> list[Point]:
    """k* of every composition."""
    curves = compositions(cells)
    return list(optima.best_per(cells, curve, lambda p: p.fast in curves).values())


Result = optima.Optimised[int, Point]


def check(data: Data[Point]) -> Result:
    curves = compositions(data.choice)
    best = optima.optima(data, curve, "k", lambda p: p.fast in curves)
    best = dict(sorted(best.items()))
    result = Result(best=best)
    fasts, line = along(data.choice, "fast", k=LINE_K)
    result.claims.append(
        claim(
            f"Xi and Theta rise as BoB-1 replace BoB-0 (k = {LINE_K}).",
            rising([c.xi for c in line], fasts, "Xi, fast") + rising([c.theta for c in line], fasts, "Theta, fast"),
            f"Xi {line[0].xi.value:.3f} -> {line[-1].xi.value:.3f}, Theta {line[0].theta.value:.3f} -> "
            f"{line[-1].theta.value:.3f} ({fasts[0]} -> {fasts[-1]} fast)",
        )
    )
    result.table = table(["swarm", *optima.HEADER], ([composition(f), *optima.row(o)] for f, o in best.items()))
    first, last = min(best), max(best)
    result.claims.append(
        claim(
            "k* falls as fast agents replace slow ones, from about 15 (50 BoB-0) to about 10 (45 BoB-1 + 5 BoB-0).",
            [Comparison(best[first].location - best[last].location, label=f"{first} vs {last} fast")],
            ", ".join(f"{f} fast: k* = {o.location.value:g}" for f, o in best.items()),
        )
    )
    result.claims.append(
        claim(
            "The optimum engagement ratio (Theta at k*) rises with the number of fast agents.",
            rising([o.balance for o in best.values()], list(best), "fast"),
            ", ".join(f"{f} fast: {fmt(o.balance)}" for f, o in best.items())
            + " (intervals include the uncertainty of k*)",
        )
    )
    return result


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    figure, (line_ax, k_ax, tx_ax) = plots.canvas(3, title)
    fasts, line = along(data.choice, "fast", k=LINE_K)
    plots.band(line_ax, fasts, [c.xi for c in line], color="tab:red", label="Ξ")
    plots.band(line_ax, fasts, [c.theta for c in line], color="tab:blue", label="Θ")
    line_ax.set(xlabel="fast BoB-1 agents of 50", ylabel="Ξ and Θ (fractions)", title=f"k = {LINE_K}")
    line_ax.legend(fontsize=8)
    for index, (fast, best) in enumerate(result.best.items()):
        ks, cells = along(data.choice, "k", fast=fast)
        colour = plots.COLOURS[index % len(plots.COLOURS)]
        plots.band(k_ax, ks, [c.xi for c in cells], color=colour, label=composition(fast))
        plots.star(k_ax, best.point.k, best.chosen.xi.value, colour)
        plots.fresh(k_ax, best.point.k, best.fresh.xi, colour)
        plots.theta_xi(tx_ax, [c.theta for c in cells], [c.xi for c in cells], color=colour)
        plots.fresh_balance(tx_ax, best.fresh.theta, best.fresh.xi, colour)
    k_ax.set(xlabel=plots.K, ylabel=plots.XI, title=plots.FRESH_NOTE)
    k_ax.title.set_fontsize(7)
    k_ax.legend(fontsize=7)
    tx_ax.set(xlabel=plots.THETA, ylabel=plots.XI, title="Θ-Ξ (k grows along each curve; ◆ k*)")
    plots.save(figure, path)


def points(fast: range, ks: list[int]) -> tuple[Point, ...]:
    return distinct([*grid(Point, fast, [LINE_K]), *grid(Point, COMPOSITIONS, ks)])


FIGURE = Figure(
    name="fast-proportion",
    title=f"Fast proportion: 0..50 BoB-1 of 50 at k = {LINE_K}, and Xi(k) per composition, t_mem = 20",
    point=Point,
    keys=("fleet.fast", "fleet.k"),
    fixed={"agent.t_mem": 20},
    full=Settings(PAPER_STEPS, points(range(0, 51, 2), FULL_K)),
    quick=Settings(QUICK_STEPS, points(range(0, 51, 5), QUICK_K[1:-1])),
    check=check,
    plot=plot,
    held_out=held_out,
)
