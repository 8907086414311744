"""Beyond the paper (MODEL.md 9.3): the adaptive agent (agent.adapt = engagement, docs/ADAPTIVE.md) against
the best fixed k of each condition and against the preset's k = 14, over a suite of conditions.

The suite: the 12 tuning conditions (4 compositions x J = 1, 2, 3 at the paper's density, on an ideal sea)
on which the rule's defaults were chosen, and 52 held out from that tuning: each of 6 departures (two
densities of the transition region, radio ranges 3 and 6, beacon loss 0.3, pose noise 0.5) for every
composition with J = 1 and 3, and all three sea departures at once for every composition with J = 2.
In each condition a fixed-k sweep gives the best fixed k, chosen on the grid's replicas; the best fixed
k, k = 14 and the adaptive agent are then all valued on the same fresh replicas.
"""

import math
from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import plots
from bob_sim.experiments.claims import Comparison, Findings, claim, composition, fmt, table
from bob_sim.experiments.figure import QUICK_STEPS, Cell, Data, Figure, Settings
from bob_sim.experiments.optima import best_per
from bob_sim.experiments.statistics import Estimate

ADAPTIVE_STEPS = 100_000  # a quarter of the paper's runs: 64 conditions x 11 points
FIXED_K = [2, 4, 6, 8, 10, 12, 14, 17, 20, 25]
PRESET_K = 14
COMPOSITIONS = [0, 15, 30, 45]  # BoB-1 of 50
GOAL = 0.95  # of the best fixed k's Xi, in every condition
FRESH = 6  # fresh replicas of the three valued cells of each of the 64 conditions


class Condition(NamedTuple):
    fast: int
    targets: int
    arena: float
    radio_range: float | None  # None: unlimited
    loss: float
    pose_sigma: float


class Point(NamedTuple):
    fast: int
    targets: int
    arena: float
    radio_range: float | None
    loss: float
    pose_sigma: float
    adapt: str  # "none" (a fixed k) or "engagement"
    k: int  # the fixed k, or the adaptive agent's initial k


def base(fast: int, targets: int) -> Condition:
    return Condition(fast, targets, 30.0, None, 0.0, 0.0)


DEPARTURES = {  # name -> the fields it changes from the base condition
    "density 0.125 (L = 20)": {"arena": 20.0},
    "density 0.031 (L = 40)": {"arena": 40.0},
    "radio range 3": {"radio_range": 3.0},
    "radio range 6": {"radio_range": 6.0},
    "loss 0.3": {"loss": 0.3},
    "pose noise 0.5": {"pose_sigma": 0.5},
}
COMBINED = {"radio_range": 6.0, "loss": 0.3, "pose_sigma": 0.5}


def conditions() -> dict[Condition, str]:
    """Every condition of the suite -> its group: 'tuning' or the departure it holds out."""
    suite = {base(f, j): "tuning" for f in COMPOSITIONS for j in (1, 2, 3)}
    for name, change in DEPARTURES.items():
        suite |= {base(f, j)._replace(**change): name for f in COMPOSITIONS for j in (1, 3)}
    suite |= {base(f, 2)._replace(**COMBINED): "range 6 + loss 0.3 + noise 0.5" for f in COMPOSITIONS}
    return suite


SUITE = conditions()


def condition(point: Point) -> Condition:
    return Condition(*point[:6])


def points() -> tuple[Point, ...]:
    return tuple(
        Point(*c, rule, k) for c in SUITE for rule, k in [*(("none", k) for k in FIXED_K), ("engagement", PRESET_K)]
    )


def fixed(point: Point) -> bool:
    return point.adapt == "none"


def valued(c: Condition, best: Point) -> tuple[Point, Point, Point]:
    """The condition's best fixed k, k = 14 and the adaptive agent."""
    return best, Point(*c, "none", PRESET_K), Point(*c, "engagement", PRESET_K)


def held_out(cells) -> list[Point]:
    best = best_per(cells, condition, fixed)
    return [p for c, b in best.items() for p in valued(c, b)]


def name(c: Condition) -> str:
    parts = [composition(c.fast), f"J={c.targets}"]
    if c.arena != 30.0:
        parts.append(f"L={c.arena:g}")
    if c.radio_range is not None:
        parts.append(f"r_c={c.radio_range:g}")
    if c.loss:
        parts.append(f"p={c.loss:g}")
    if c.pose_sigma:
        parts.append(f"σ_p={c.pose_sigma:g}")
    return ", ".join(parts)


def check(data: Data[Point]) -> Findings:
    found = Findings()
    best = best_per(data.choice, condition, fixed)
    goal, beat, rows = {"tuning": [], "held out": []}, {"tuning": [], "held out": []}, []
    for c, b in best.items():
        top, preset, adaptive = (data.fresh[p] for p in valued(c, b))
        group = "tuning" if SUITE[c] == "tuning" else "held out"
        goal[group].append(Comparison(adaptive.xi - top.xi * GOAL, label=name(c)))
        beat[group].append(Comparison(adaptive.xi - preset.xi, label=name(c)))
        rows.append([name(c), SUITE[c], b.k, fmt(top.xi), fmt(preset.xi), fmt(adaptive.xi),
                     f"{adaptive.xi.value / top.xi.value:.2f}" if top.xi.value else "n/a"])  # fmt: skip
    for group in ("tuning", "held out"):
        found.claims.append(claim(
            f"The adaptive agent reaches at least {GOAL:.0%} of the best fixed k's Xi in every {group} condition.",
            goal[group], f"{len(goal[group])} conditions",
        ))  # fmt: skip
        wins = sum(t.quantity.interval()[0] > 0 for t in beat[group])
        losses = sum(t.quantity.interval()[1] < 0 for t in beat[group])
        found.claims.append(claim(
            f"The adaptive agent beats the preset's k = {PRESET_K} in most {group} conditions.",
            [Comparison(_share(wins, len(beat[group])))],
            f"better in {wins}, worse in {losses}, within noise in {len(beat[group]) - wins - losses} "
            f"of {len(beat[group])}",
        ))  # fmt: skip
    found.table = table(["condition", "group", "best fixed k", "Ξ best k (fresh)", f"Ξ k={PRESET_K} (fresh)",
                         "Ξ adaptive (fresh)", "adaptive / best"], rows)  # fmt: skip
    return found


def _share(wins: int, total: int) -> Estimate:
    """'In more than half the conditions' as a quantity > 0 known exactly (a count of significant wins)."""
    return Estimate(wins / total - 0.5 if total else -0.5, 0.0, math.inf)


def plot(data: Data[Point], found: Findings, title: str, path: Path) -> None:
    best = best_per(data.choice, condition, fixed)
    ordered = sorted(best, key=lambda c: (SUITE[c] != "tuning", SUITE[c], c.fast, c.targets))
    figure, (ax,) = plots.canvas(1, title, width=14.0, height=5.5)
    top = GOAL
    for index, (label, pick) in enumerate((("best fixed k", 0), (f"k = {PRESET_K}", 1), ("adaptive", 2))):
        cells: list[Cell] = [data.fresh[valued(c, best[c])[pick]] for c in ordered]
        xs = [i + (index - 1) * 0.25 for i in range(len(ordered))]
        ratio = [c.xi.value / data.fresh[best[o]].xi.value if data.fresh[best[o]].xi.value else 0.0
                 for c, o in zip(cells, ordered, strict=True)]  # fmt: skip
        ax.bar(xs, ratio, width=0.25, color=plots.COLOURS[index], label=label)
        top = max(top, *ratio)
    ax.axhline(GOAL, color="black", linewidth=0.8, linestyle="--")
    ax.set_xticks(range(len(ordered)), [name(c) for c in ordered], rotation=90, fontsize=5)
    ax.set(ylabel="Ξ / Ξ of the best fixed k (fresh replicas)", ylim=(0, 1.05 * max(top, 1.1)))
    ax.legend(fontsize=7)
    plots.save(figure, path)


FIGURE = Figure(
    name="adaptive",
    title="The adaptive agent against the best fixed k and k = 14, in 64 conditions (12 tuning, 52 held out)",
    point=Point,
    keys=(
        "fleet.fast",
        "targets.count",
        "world.arena",
        "radio.range",
        "radio.loss",
        "sensing.pose_sigma",
        "agent.adapt",
        "fleet.k",
    ),
    fixed={"agent.t_mem": 20},
    full=Settings(ADAPTIVE_STEPS, points(), fresh=FRESH),
    quick=Settings(QUICK_STEPS, points(), fresh=FRESH),
    check=check,
    plot=plot,
    held_out=held_out,
)
