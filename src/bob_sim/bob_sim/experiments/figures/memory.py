"""The paper's memory figure: Xi(t_mem) and Theta(t_mem) of 15 BoB-1 + 35 BoB-0 and of 50 BoB-0, k = 14, J = 1."""

from collections.abc import Callable, Hashable, Mapping
from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import optima, plots
from bob_sim.experiments.claims import NEGLIGIBLE, Comparison, claim, composition, fmt, rising, table
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Data, Figure, Settings, along, grid

SWARMS = [0, 15]  # fast agents of 50
# Full mode: every t_mem up to 20, where the gain and the optimum lie, then every third (31 values).
FULL_MEMORY = [*range(21), *range(23, 51, 3)]
QUICK_MEMORY = [0, 1, 2, 3, 5, 8, 12, 16, 20, 25, 30, 40, 50]
LITTLE = 5  # "a little memory": half of the gain by this t_mem


class Point(NamedTuple):
    fast: int
    t_mem: int


def curve(point: Point) -> int:
    return point.fast


Result = optima.Optimised[int, Point]


def check(data: Data[Point]) -> Result:
    best = optima.optima(data, curve, "t_mem")
    result = Result(best=best)
    fails, helps, degrades, rises, rows = [], [], [], [], []
    for fast, opt in best.items():
        xs, cells = along(data.choice, "t_mem", fast=fast)
        name, top = composition(fast), opt.fresh.xi
        none, longest = cells[0], cells[-1]
        little = max(i for i, x in enumerate(xs) if x <= LITTLE)
        fails.append(Comparison(0.5 * top - none.xi, label=name))
        helps.append(Comparison(cells[little].xi - 0.5 * none.xi - 0.5 * top, label=name))
        degrades.append(Comparison(top - longest.xi, NEGLIGIBLE, name))
        after = xs.index(opt.point.t_mem)
        if after < len(xs) - 1:  # a curve whose best t_mem is the longest has nothing after it: no test
            rises += rising([c.theta for c in cells[after:]], [f"t_mem={x}" for x in xs[after:]], name)
        rows.append([name, *optima.row(opt), fmt(none.xi), fmt(longest.xi), fmt(longest.theta)])
    result.table = table(["swarm", *optima.HEADER, "Ξ at t_mem = 0", "Ξ at the longest", "Θ at the longest"], rows)
    result.claims += [
        claim("Without memory (t_mem = 0) the swarm fails to track: Xi(0) is below half of the best Xi.", fails),
        claim(f"A little memory helps sharply: half of the gain is reached by t_mem = {LITTLE}.", helps),
        claim("Memory longer than the optimum degrades Xi (at the longest t_mem).", degrades),
        claim("... while Theta keeps rising with t_mem (from the optimum on).", rises),
    ]
    return result


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    plot_curves(data, result.best, title, path, composition, dashed=lambda fast: not fast)


def plot_curves(
    data: Data,
    best: Mapping[Hashable, optima.Optimum],
    title: str,
    path: Path,
    label: Callable[[Hashable], str],
    dashed: Callable[[Hashable], bool] = lambda _: False,
) -> None:
    """Xi(t_mem) and Theta(t_mem), one curve per optimum's group, the chosen t_mem starred and valued on fresh
    replicas. (Shared with the memory x speed figure.)"""
    figure, (xi_ax, theta_ax) = plots.canvas(2, title)
    for index, (group, opt) in enumerate(best.items()):
        fixed = {k: v for k, v in opt.point._asdict().items() if k != "t_mem"}
        xs, cells = along(data.choice, "t_mem", **fixed)
        colour = plots.COLOURS[index % len(plots.COLOURS)]
        style = {"color": colour, "linestyle": "--" if dashed(group) else "-", "label": label(group)}
        plots.band(xi_ax, xs, [c.xi for c in cells], **style)
        plots.band(theta_ax, xs, [c.theta for c in cells], **style)
        plots.star(xi_ax, opt.point.t_mem, opt.chosen.xi.value, colour)
        plots.fresh(xi_ax, opt.point.t_mem, opt.fresh.xi, colour)
    xi_ax.set(xlabel=plots.T_MEM, ylabel=plots.XI, title=plots.FRESH_NOTE)
    xi_ax.title.set_fontsize(7)
    theta_ax.set(xlabel=plots.T_MEM, ylabel=plots.THETA)
    theta_ax.legend(fontsize=8, loc="lower right")  # where both figures' Theta curves leave room
    plots.save(figure, path)


FIGURE = Figure(
    name="memory",
    title="Memory length t_mem: 15 BoB-1 + 35 BoB-0 vs 50 BoB-0, k = 14, J = 1",
    point=Point,
    keys=("fleet.fast", "agent.t_mem"),
    fixed={"fleet.k": 14},
    full=Settings(PAPER_STEPS, tuple(grid(Point, SWARMS, FULL_MEMORY))),
    quick=Settings(QUICK_STEPS, tuple(grid(Point, SWARMS, QUICK_MEMORY))),
    check=check,
    plot=plot,
    held_out=optima.best_of_each(curve),
)
