"""The paper's Figure 2: the Theta-Xi relation across J for 15 BoB-1 + 35 BoB-0, k varied along each curve.

The paper reads from it that the optimum exploration-exploitation balance (Theta at the k that maximises Xi)
stays the same whatever the number of targets, so that k* must fall as J grows to keep it.
"""

from pathlib import Path
from typing import NamedTuple

import numpy as np

from bob_sim.experiments import optima, plots
from bob_sim.experiments.claims import SAME, Comparison, alike, claim, fmt, table
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Data, Figure, Settings, along, grid
from bob_sim.experiments.figures.k_sweep import FULL_K, QUICK_K, TARGETS

FAST = 15
SHADES = ("Blues", "Oranges", "Greens", "Reds", "Purples")


class Point(NamedTuple):
    targets: int  # J
    k: int


def curve(point: Point) -> int:
    return point.targets


Result = optima.Optimised[int, Point]


def check(data: Data[Point]) -> Result:
    best = optima.optima(data, curve, "k")
    result = Result(best=best)
    result.table = table(["J", *optima.HEADER], ([j, *optima.row(o)] for j, o in best.items()))
    counts = sorted(best)
    result.claims.append(
        claim(
            f"The optimum balance (Theta at k*) stays the same whatever J (within ±{SAME:g}).",
            alike({f"J={j}": best[j].balance for j in counts}, SAME),
            ", ".join(f"J={j}: Theta* {fmt(best[j].balance)} at k* = {best[j].point.k}" for j in counts)
            + " (intervals include the uncertainty of k*)",
        )
    )
    result.claims.append(
        claim(
            f"k* falls as J grows ({FAST} BoB-1 + {50 - FAST} BoB-0).",
            [
                Comparison(
                    best[counts[0]].location - best[counts[-1]].location, label=f"J={counts[0]} vs J={counts[-1]}"
                )
            ],
            "k* " + " -> ".join(f"{best[j].location.value:g}" for j in counts),
        )
    )
    return result


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    figure, (tx_ax, xi_ax) = plots.canvas(2, title, width=5.0)
    for index, (j, best) in enumerate(result.best.items()):
        colour = plots.COLOURS[index]
        ks, cells = along(data.choice, "k", targets=j)
        xi, theta = [c.xi for c in cells], [c.theta for c in cells]
        tx_ax.plot([t.value for t in theta], [x.value for x in xi], color=colour, linewidth=0.8, alpha=0.6)
        shades = np.linspace(0.35, 1.0, len(ks))
        tx_ax.scatter([t.value for t in theta], [x.value for x in xi], c=shades, cmap=SHADES[index], vmin=0, vmax=1,
                      s=18, edgecolors=colour, linewidths=0.5, label=f"J={j}", zorder=3)  # fmt: skip
        plots.fresh_balance(tx_ax, best.fresh.theta, best.fresh.xi, colour)
        plots.band(xi_ax, ks, xi, color=colour, label=f"J={j}")
        plots.star(xi_ax, best.point.k, best.chosen.xi.value, colour)
        plots.fresh(xi_ax, best.point.k, best.fresh.xi, colour)
    tx_ax.set(xlabel=plots.THETA, ylabel=plots.XI, title="darker: larger k; ◆: k* on fresh replicas (95% CI)")
    xi_ax.set(xlabel=plots.K, ylabel=plots.XI, title=plots.FRESH_NOTE)
    for ax in (tx_ax, xi_ax):
        ax.title.set_fontsize(8)
        ax.legend(fontsize=8)
    plots.save(figure, path)


FIGURE = Figure(
    name="theta-xi",
    title=f"Theta-Xi across J: {FAST} BoB-1 + {50 - FAST} BoB-0, J = 1, 2, 3 targets, k varied, t_mem = 20",
    point=Point,
    keys=("targets.count", "fleet.k"),
    fixed={"fleet.fast": FAST, "agent.t_mem": 20},
    full=Settings(PAPER_STEPS, tuple(grid(Point, TARGETS, FULL_K))),
    quick=Settings(QUICK_STEPS, tuple(grid(Point, TARGETS, QUICK_K))),
    check=check,
    plot=plot,
    held_out=optima.best_of_each(curve),
)
