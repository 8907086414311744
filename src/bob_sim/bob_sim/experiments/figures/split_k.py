"""The paper's split-k figure: 30 BoB-0 with k_s neighbours and 10 BoB-1 with k_f, J = 1, t_mem = 20.

The paper finds its optimum at k_s = k_f = 10 and no differentiated strategy better. Whether k_f > k_s beats a
common k is decided on fresh replicas: the best cell with k_s = k_f, the best with k_f > k_s and the best with
k_f < k_s (each chosen on the grid's replicas), the cells NAMED below and every other common-k cell are all run
again on fresh replicas and compared there. A variant of the model (another repulsion neighbour count, a
symmetric network) is one more figure: `dataclasses.replace(FIGURE, name=..., fixed={**FIGURE.fixed, key: value})`.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bob_sim.experiments import optima, plots
from bob_sim.experiments.claims import NEGLIGIBLE, Claim, Comparison, Findings, claim, decide, fmt, table, tally
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Data, Figure, Settings, grid
from bob_sim.experiments.statistics import Estimate

FULL_K = list(range(2, 25, 2))
QUICK_K = [2, 6, 10, 14, 18, 24]
PAPER = (10, 10)
NAMED = [(6, 14), (10, 14), (10, 10), (14, 14)]  # valued on fresh replicas whenever the grid has them
COMMON, MORE, FEWER = "best k_s = k_f", "best k_f > k_s", "best k_f < k_s"


class Point(NamedTuple):
    k_s: int  # neighbours of each slow agent
    k_f: int  # neighbours of each fast agent


PAIRS = [(Point(6, 14), Point(14, 14)), (Point(10, 14), Point(10, 10))]  # differences shown in the table


def kind(point: Point) -> str:
    return COMMON if point.k_s == point.k_f else (MORE if point.k_f > point.k_s else FEWER)


def chosen(cells) -> dict[str, Point]:
    """The best cell of each kind on the grid's replicas."""
    return optima.best_per(cells, kind)


def held_out(cells) -> list[Point]:
    """The best cell of each kind, the named cells the grid has, and every common-k cell (so that "beats the best
    common k" is judged on fresh replicas throughout)."""
    named = [Point(*n) for n in NAMED if Point(*n) in cells]
    return [*chosen(cells).values(), *named, *(p for p in cells if kind(p) == COMMON)]


@dataclass
class Result(Findings):
    chosen: dict[str, Point] = field(default_factory=dict)


def check(data: Data[Point]) -> Result:
    picks = chosen(data.choice)
    result = Result(chosen=picks)
    fresh = {p: data.fresh[p] for p in held_out(data.choice)}
    roles = {p: [role for role, q in picks.items() if q == p] + (["named"] if tuple(p) in NAMED else [])
             or ["common k"] for p in fresh}  # fmt: skip
    result.table = table(
        ["k_s", "k_f", "why held out", "Ξ, choosing replicas", "Ξ, fresh replicas", "fresh replicas"],
        ([p.k_s, p.k_f, ", ".join(roles[p]), fmt(data.choice[p].xi), fmt(c.xi), c.replicas] for p, c in fresh.items()),
    )
    pairs = [(a, b) for a, b in PAIRS if a in fresh and b in fresh]
    if pairs:
        differences = ([f"({a.k_s},{a.k_f}) - ({b.k_s},{b.k_f})", fmt(fresh[a].xi - fresh[b].xi)] for a, b in pairs)
        result.table += ["", *table(["difference on fresh replicas", "Ξ [95% CI]"], differences)]

    def value(
        p: Point,
    ) -> Estimate:  # a cell's Xi: on fresh replicas where held out (the chosen ones), else on the grid's
        return fresh[p].xi if p in fresh else data.choice[p].xi

    paper = Point(*PAPER)
    if paper in fresh:
        result.claims.append(
            claim(
                f"The optimum is at k_s = k_f = {PAPER[0]} (as good as every other cell, within {NEGLIGIBLE:g}).",
                [Comparison(value(paper) - value(p) + NEGLIGIBLE, label=f"({p.k_s},{p.k_f})")
                 for p in data.choice if p != paper],
                f"Xi{PAPER} = {fmt(fresh[paper].xi)} on fresh replicas",
            )
        )  # fmt: skip
    commons = [p for p in data.choice if kind(p) == COMMON]
    differentiated = max((picks[k] for k in (MORE, FEWER) if k in picks), key=lambda p: data.choice[p].xi.value)
    result.claims.append(
        _beats("No differentiated strategy (k_s != k_f) beats the best common k.", differentiated, commons, value, True)
    )
    if MORE in picks:
        result.claims.append(
            _beats("(The question) k_f > k_s, fast agents with more neighbours, beats the best common k.",
                   picks[MORE], commons, value, False)
        )  # fmt: skip
    return result


def _beats(text: str, a: Point, commons: list[Point], value: Callable[[Point], Estimate], negated: bool) -> Claim:
    """The claim that cell a beats every common-k cell (or, `negated`, that it does not), held-out cells valued on
    their fresh replicas and the others on the grid's."""
    tests = [Comparison(value(a) - value(c), NEGLIGIBLE, f"({a.k_s},{a.k_f}) vs ({c.k_s},{c.k_f})") for c in commons]
    best = max(commons, key=lambda c: value(c).value)
    numbers = (
        f"({a.k_s},{a.k_f}) {fmt(value(a))} vs the best common ({best.k_s},{best.k_f}) {fmt(value(best))}; "
        f"difference {fmt(value(a) - value(best))}; against each of the {len(commons)} common cells: {tally(tests)}"
    )
    verdict = decide(tests)
    return Claim(text, verdict.negated() if negated else verdict, numbers, tuple(tests), negated)


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    figure, (heat_ax, fresh_ax) = plots.canvas(2, title, width=5.0)
    ks = sorted({p.k_s for p in data.choice})
    kf = sorted({p.k_f for p in data.choice})
    heat = np.full((len(kf), len(ks)), np.nan)
    for p, c in data.choice.items():
        heat[kf.index(p.k_f), ks.index(p.k_s)] = c.xi.value
    image = heat_ax.imshow(heat, origin="lower", cmap="viridis", aspect="auto")
    heat_ax.set_xticks(range(len(ks)), [str(k) for k in ks])
    heat_ax.set_yticks(range(len(kf)), [str(k) for k in kf])
    held = held_out(data.choice)
    heat_ax.plot([ks.index(p.k_s) for p in held], [kf.index(p.k_f) for p in held], marker="o", markersize=9,
                 markerfacecolor="none", markeredgecolor="white", linestyle="none")  # fmt: skip
    best = max(result.chosen.values(), key=lambda p: data.choice[p].xi.value)
    heat_ax.plot([ks.index(best.k_s)], [kf.index(best.k_f)], marker="*", markersize=14, color="white",
                 markeredgecolor="black", linestyle="none")  # fmt: skip
    heat_ax.set(xlabel="k_s: neighbours of the 30 slow agents", ylabel="k_f: neighbours of the 10 fast agents",
                title="mean Ξ on the grid's replicas; ○ held out, ★ best")  # fmt: skip
    figure.colorbar(image, ax=heat_ax, label="Ξ")
    for row, p in enumerate(held):
        colour = plots.COLOURS[row % len(plots.COLOURS)]
        value = data.fresh[p].xi
        fresh_ax.errorbar([value.value], [row], xerr=plots.half_widths([value]), **plots.FRESH_STYLE, color=colour)
        fresh_ax.plot([data.choice[p].xi.value], [row], marker="*", markersize=10, color=colour,
                      markeredgecolor="black", linestyle="none")  # fmt: skip
    fresh_ax.set_yticks(range(len(held)), [f"({p.k_s}, {p.k_f})" for p in held])
    fresh_ax.set(xlabel=plots.XI, ylabel="(k_s, k_f)", title="◆ fresh replicas (95% CI); ★ choosing replicas")
    plots.save(figure, path)


FIGURE = Figure(
    name="split-k",
    title="Split k: 30 BoB-0 with k_s and 10 BoB-1 with k_f, J = 1, t_mem = 20",
    point=Point,
    keys=("fleet.k", "fleet.k_fast"),
    fixed={"fleet.agents": 40, "fleet.fast": 10, "agent.t_mem": 20},
    full=Settings(PAPER_STEPS, tuple(grid(Point, FULL_K, FULL_K))),
    quick=Settings(QUICK_STEPS, tuple(grid(Point, QUICK_K, QUICK_K))),
    check=check,
    plot=plot,
    held_out=held_out,
)
