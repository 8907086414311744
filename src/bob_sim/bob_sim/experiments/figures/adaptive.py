"""Beyond the paper (docs/model.md 9.3): the adaptive agents (agent.adapt = engagement and anchored, docs/ADAPTIVE.md)
against the best fixed k of each condition and against the preset's k = 14, over a suite of conditions.

The suite: the 12 tuning conditions (4 compositions x J = 1, 2, 3 at the paper's density, on an ideal sea)
on which both rules' defaults were chosen; 52 held out from that tuning: each of 6 departures (two
densities of the transition region, radio ranges 3 and 6, beacon loss 0.3, pose noise 0.5) for every
composition with J = 1 and 3, and all three sea departures at once for every composition with J = 2
(they showed where `engagement` fails, and so informed the form of `anchored`); and 36 unseen, added with
`anchored` and looked at by neither design: 4 milder departures (density 0.08, radio range 4.5, loss 0.15,
pose noise 0.25) for every composition with J = 1 and 3, and the three sea ones at once with J = 2.
In each condition a fixed-k sweep gives the best fixed k, chosen on the grid's replicas; the best fixed
k, k = 14 and the adaptive agents are then all valued on the same fresh replicas.
"""

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bob_sim.experiments import plots
from bob_sim.experiments.claims import Comparison, Findings, claim, composition, fmt, table
from bob_sim.experiments.figure import QUICK_STEPS, Cell, Data, Figure, Settings
from bob_sim.experiments.optima import best_per
from bob_sim.experiments.statistics import Estimate

ADAPTIVE_STEPS = 100_000  # a quarter of the paper's runs: 100 conditions x 11 points
FIXED_K = [2, 4, 6, 8, 10, 12, 14, 17, 20, 25]
PRESET_K = 14
COMPOSITIONS = [0, 15, 30, 45]  # BoB-1 of 50
GOAL = 0.95  # of the best fixed k's Xi, in every condition
FRESH = 12  # fresh replicas of the four valued cells of each condition
RULES = ("engagement", "anchored")  # the adaptive rules, in the order they were designed
GROUPS = ("tuning", "held out", "unseen")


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
    adapt: str  # "none" (a fixed k), or one of RULES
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
UNSEEN = {  # milder departures, added with the anchored rule after its design and tuning
    "density 0.08 (L = 25)": {"arena": 25.0},
    "radio range 4.5": {"radio_range": 4.5},
    "loss 0.15": {"loss": 0.15},
    "pose noise 0.25": {"pose_sigma": 0.25},
}
UNSEEN_COMBINED = {"radio_range": 4.5, "loss": 0.15, "pose_sigma": 0.25}


def departures(changes: dict[str, dict], combined: dict, combined_name: str) -> dict[Condition, str]:
    """Each departure for every composition with J = 1 and 3, and the combined one with J = 2."""
    suite = {}
    for name, change in changes.items():
        suite |= {base(f, j)._replace(**change): name for f in COMPOSITIONS for j in (1, 3)}
    return suite | {base(f, 2)._replace(**combined): combined_name for f in COMPOSITIONS}


TUNING = {base(f, j): "tuning" for f in COMPOSITIONS for j in (1, 2, 3)}
HELD_OUT = departures(DEPARTURES, COMBINED, "range 6 + loss 0.3 + noise 0.5")
UNSEEN_SUITE = departures(UNSEEN, UNSEEN_COMBINED, "range 4.5 + loss 0.15 + noise 0.25")
SUITE = TUNING | HELD_OUT | UNSEEN_SUITE  # condition -> its departure ('tuning' for none); later groups append


def group(c: Condition) -> str:
    return "tuning" if c in TUNING else "held out" if c in HELD_OUT else "unseen"


def condition(point: Point) -> Condition:
    return Condition(*point[:6])


def points() -> tuple[Point, ...]:
    """The grid: the fixed-k sweep and the first rule of every condition (a resumed run only appends)."""
    return tuple(
        Point(*c, rule, k) for c in SUITE for rule, k in [*(("none", k) for k in FIXED_K), (RULES[0], PRESET_K)]
    )


def fixed(point: Point) -> bool:
    return point.adapt == "none"


def valued(c: Condition, best: Point) -> tuple[Point, ...]:
    """The condition's best fixed k, k = 14 and each adaptive rule."""
    return best, Point(*c, "none", PRESET_K), *(Point(*c, rule, PRESET_K) for rule in RULES)


def held_out(cells) -> list[Point]:
    """The cells each condition values (its best fixed k may be the preset's)."""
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
    goal = {(rule, g): [] for rule in RULES for g in GROUPS}
    beat = {(rule, g): [] for rule in RULES for g in GROUPS}
    rows, ratios = [], {}  # ratios: (departure, rule) -> [(Xi / Xi of the best fixed k, above k = 14)]
    for c, b in best.items():
        top, preset, *rules = (data.fresh[p] for p in valued(c, b))
        shares = []
        for rule, cell in zip(RULES, rules, strict=True):
            goal[rule, group(c)].append(Comparison(cell.xi - top.xi * GOAL, label=name(c)))
            beat[rule, group(c)].append(Comparison(cell.xi - preset.xi, label=name(c)))
            ratio = cell.xi.value / top.xi.value if top.xi.value else math.nan
            ratios.setdefault((SUITE[c], rule), []).append((ratio, cell.xi.value > preset.xi.value))
            shares.append(f"{ratio:.3f}")
        rows.append([name(c), SUITE[c], b.k, fmt(top.xi), fmt(preset.xi), *(fmt(cell.xi) for cell in rules), *shares])
    for rule in RULES:
        for g in GROUPS:
            found.claims.append(claim(
                f"`{rule}` reaches at least {GOAL:.0%} of the best fixed k's Xi in every {g} condition.",
                goal[rule, g], f"{len(goal[rule, g])} conditions",
            ))  # fmt: skip
            wins = sum(t.quantity.interval()[0] > 0 for t in beat[rule, g])
            losses = sum(t.quantity.interval()[1] < 0 for t in beat[rule, g])
            found.claims.append(claim(
                f"`{rule}` beats the preset's k = {PRESET_K} in most {g} conditions.",
                [Comparison(_share(wins, len(beat[rule, g])))],
                f"better in {wins}, worse in {losses}, within noise in {len(beat[rule, g]) - wins - losses} "
                f"of {len(beat[rule, g])}",
            ))  # fmt: skip
    found.table = baselines(data, best)
    found.details = [*by_departure(ratios), "", *table(
        ["condition", "group", "best fixed k", "Ξ best k (fresh)", f"Ξ k={PRESET_K} (fresh)",
         *(f"Ξ {rule} (fresh)" for rule in RULES), *(f"{rule} / best" for rule in RULES)], rows,
    )]  # fmt: skip
    return found


def single_k(data: Data[Point], best: dict[Condition, Point]) -> int:
    """The one fixed k best over the tuning conditions: the highest mean of Xi(k) / Xi(the condition's best k), on
    the grid's runs (the smaller k on ties)."""

    def mean_share(k: int) -> float:
        shares = [data.choice[Point(*c, "none", k)].xi.value / data.choice[best[c]].xi.value
                  for c in TUNING if c in best]  # fmt: skip
        return sum(shares) / len(shares)

    return max(FIXED_K, key=lambda k: (mean_share(k), -k))


def policies(data: Data[Point], best: dict[Condition, Point]) -> dict[str, tuple[str, dict[Condition, Cell]]]:
    """Every way of setting k, with how it is set and its Xi cell in each condition: the oracle that knows each
    condition's best fixed k (valued on fresh runs), the one fixed k best over the tuning conditions (on the grid's
    runs), the preset's k and each adaptive rule (fresh runs). A rule added to RULES gets its row."""
    k = single_k(data, best)
    found = {
        "oracle": ("each condition's best fixed k, chosen on the grid's runs",
                   {c: data.fresh[b] for c, b in best.items()}),
        f"k = {k} everywhere": ("the one fixed k best over the 12 tuning conditions (grid runs)",
                                {c: data.choice[Point(*c, "none", k)] for c in best}),
        f"k = {PRESET_K} everywhere": ("the preset's k", {c: data.fresh[Point(*c, "none", PRESET_K)] for c in best}),
    }  # fmt: skip
    for rule in RULES:
        found[f"`{rule}`"] = ("adaptive rule, each buoy its own k", {c: data.fresh[Point(*c, rule, PRESET_K)]
                                                                     for c in best})  # fmt: skip
    return found


def baselines(data: Data[Point], best: dict[Condition, Point]) -> list[str]:
    """Per policy and group of conditions: how many reach GOAL of the oracle's Xi, the smallest and the mean share."""
    oracle = {c: data.fresh[b].xi.value for c, b in best.items()}
    rows = []
    for name_, (how, cells) in policies(data, best).items():
        row = [name_, how]
        for g in (*GROUPS, "all"):
            shares = [cells[c].xi.value / oracle[c] for c in best if g in ("all", group(c)) and oracle[c]]
            row.append(f"{sum(s >= GOAL for s in shares)} of {len(shares)}; {min(shares):.2f}; "
                       f"{sum(shares) / len(shares):.3f}" if shares else "-")  # fmt: skip
        rows.append(row)
    header = ["policy", "how k is set", *(f"{g}: >= {GOAL:.2f}; min; mean" for g in (*GROUPS, "all"))]
    return table(header, rows)


def by_departure(ratios: dict[tuple[str, str], list[tuple[float, bool]]]) -> list[str]:
    """Per departure and rule: min and mean of Xi / Xi of the best fixed k, and how many conditions are at
    >= GOAL and above k = 14 (point estimates, on the fresh replicas)."""
    rows = []
    for (departure, rule), values in ratios.items():
        share = [r for r, _ in values]
        rows.append([departure, rule, len(values), f"{min(share):.3f}", f"{sum(share) / len(share):.3f}",
                     sum(r >= GOAL for r in share), sum(above for _, above in values)])  # fmt: skip
    return table(["departure", "rule", "conditions", "min / best", "mean / best", f">= {GOAL:.2f}",
                  f"above k = {PRESET_K}"], rows)  # fmt: skip


def _share(wins: int, total: int) -> Estimate:
    """'In more than half the conditions' as a quantity > 0 known exactly (a count of significant wins)."""
    return Estimate(wins / total - 0.5 if total else -0.5, 0.0, math.inf)


def plot(data: Data[Point], found: Findings, title: str, path: Path) -> None:
    """Per group of conditions, each policy's Xi as a share of the oracle's (one dot per condition, the bar its
    median), against the goal of 95%."""
    best = best_per(data.choice, condition, fixed)
    oracle = {c: data.fresh[b].xi.value for c, b in best.items()}
    chosen = {n: cells for n, (_, cells) in policies(data, best).items() if n != "oracle"}
    figure, axes = plots.canvas(len(GROUPS), title, width=3.8, height=3.6)
    rng = np.random.default_rng(0)  # the dots' horizontal jitter only
    for ax, g in zip(axes, GROUPS, strict=True):
        conditions = [c for c in best if group(c) == g and oracle[c]]
        for index, cells in enumerate(chosen.values()):
            shares = np.array([cells[c].xi.value / oracle[c] for c in conditions])
            xs = index + rng.uniform(-0.18, 0.18, shares.size)
            ax.plot(xs, shares, marker="o", markersize=3, linestyle="none", alpha=0.6,
                    color=plots.COLOURS[index % len(plots.COLOURS)])  # fmt: skip
            ax.plot([index - 0.3, index + 0.3], [np.median(shares)] * 2, color="black", linewidth=1.5)
        ax.axhline(GOAL, color="black", linewidth=0.8, linestyle="--")
        ax.axhline(1.0, color="grey", linewidth=0.8)
        ax.set_xticks(range(len(chosen)), [label.strip("`") for label in chosen], rotation=30, ha="right")
        ax.set_title(f"{g}: {len(conditions)} conditions", fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    low = min(min(ax.get_ylim()[0] for ax in axes), 0.9)
    high = max(ax.get_ylim()[1] for ax in axes)
    for ax in axes:
        ax.set_ylim(low, high)
    axes[0].set_ylabel("Ξ / Ξ of the oracle (- - 95%)")
    plots.save(figure, path)


FIGURE = Figure(
    name="adaptive",
    title=f"The adaptive agents against the best fixed k and k = 14, in {len(SUITE)} conditions ({len(TUNING)} tuning, "
    f"{len(HELD_OUT)} held out, {len(UNSEEN_SUITE)} unseen)",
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
