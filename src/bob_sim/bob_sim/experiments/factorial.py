"""The modelling choices where the paper and its group's reference code differ, crossed in a full factorial, at
the cells where this project disagrees with the paper and where runs are lost.

The four choices (docs/model.md, sections 3 and 4), each with the project's default first:
- the target's free motion: straight on (the reference code) or towards random waypoints (the paper's prose);
- its encounter counter: leaky (the reference code) or strict, reset when free (the paper's "consecutive");
- the agents' update order: synchronous (the project) or sequential, in index order (the reference code);
- the attraction gains (c, omega): (0.5, 1), the paper's Algorithm 1, or (2, 2), the reference code's.

The cells, at every one of the 16 combinations:
- split-k (30 BoB-0 with k_s, 10 BoB-1 with k_f, J = 1): (6, 14), the project's best, against the paper's optimum
  (10, 10) and the common k = 14 and 18;
- Theta* across J (15 BoB-1 + 35 BoB-0): each J's smoothed peak over a k window wide enough for the peak to move,
  J = 1 and J = 3;
- the saturation boundary (50 BoB-0, k = 14): Xi over arenas from density 1.4 to 0.2 per unit area, where the
  paper's boundary (1) and the project's (0.37) lie;
- lost runs: 45 BoB-1 + 5 BoB-0, J = 1, k = 22 (2 of its 20 exploratory runs were lost), 400,000 steps, with each
  run's longest stretch without a target seen.
Every run but the lost-run cell's is 100,000 steps: the effects in question are 15% to a factor of 2.7, far above
what the shorter runs blur. The seed is 34 (the exploratory rows use 0, the confirmatory 33).
"""

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bob_sim.experiments.confirmatory.design import FACTOR, NEGLIGIBLE, PAPER_HIGH, SAME, Family
from bob_sim.experiments.confirmatory.measures import Pool, by_configuration, is_lost, log_draws, log_ratio
from bob_sim.experiments.confirmatory.paper import percent
from bob_sim.experiments.confirmatory.peaks import Peak, peak
from bob_sim.experiments.lost_replay import longest_unseen
from bob_sim.experiments.statistics import Draws, Estimate, crossings
from bob_sim.experiments.sweep import Task, run_task

SEED = 34
STEPS = 100_000
LOST_STEPS = 400_000
REPLICAS = 10
LOST_REPLICAS = 20
GAP = 10_000  # an unseen stretch at least this long counts as a gap (a normal run's are hundreds of steps)

CHOICES: dict[str, tuple[tuple[str, dict], tuple[str, dict]]] = {
    "free motion": (("straight", {"targets.free_motion": "straight"}),
                    ("waypoint", {"targets.free_motion": "waypoint"})),
    "counter": (("leaky", {"targets.counter": "leaky"}), ("strict", {"targets.counter": "strict"})),
    "update order": (("synchronous", {"engine.update_order": "synchronous"}),
                     ("sequential", {"engine.update_order": "sequential"})),
    "c, omega": (("0.5, 1", {"agent.c": 0.5, "agent.omega": 1.0}), ("2, 2", {"agent.c": 2.0, "agent.omega": 2.0})),
}  # fmt: skip
PAPER = {"free motion": "waypoint", "counter": "strict", "c, omega": "0.5, 1"}  # the paper's text; order: not said

SPLIT = {"fleet.agents": 40, "fleet.fast": 10, "agent.t_mem": 20}
SPLIT_CELLS = ((6, 14), (10, 10), (14, 14), (18, 18))
THETA_FAST = 15
THETA_WINDOWS = {1: (6, 8, 10, 12, 14, 17, 20), 3: (4, 5, 6, 7, 8, 10, 12)}
SATURATION_ARENAS = (5.92, 7.21, 8.77, 10.68, 12.99, 15.81)  # 50 agents: densities 1.43 .. 0.20
LOST_CELL = {"fleet.fast": 45, "targets.count": 1, "agent.t_mem": 20}
LOST_K = 22


@dataclass(frozen=True)
class Combination:
    """One setting of every choice: the labels (in CHOICES order) and their overrides."""

    labels: tuple[str, ...]
    overrides: Mapping[str, object]

    @property
    def name(self) -> str:
        return "-".join(label.replace(", ", "_") for label in self.labels)

    def is_(self, choice: str, label: str) -> bool:
        return self.labels[list(CHOICES).index(choice)] == label


def combinations() -> list[Combination]:
    """The 16 combinations, the project's defaults first."""
    found = []
    for picks in itertools.product(*CHOICES.values()):
        overrides = {k: v for _, change in picks for k, v in change.items()}
        found.append(Combination(tuple(label for label, _ in picks), overrides))
    return found


def families(short: bool) -> tuple[Family, ...]:
    """The 100,000-step families (`short`) or the lost-run cell's 400,000-step ones: one per combination."""
    found = []
    for combo in combinations():
        fixed = dict(combo.overrides)
        if short:
            found.append(Family(f"{combo.name}/split-k", {**fixed, **SPLIT}, ("fleet.k", "fleet.k_fast"), SPLIT_CELLS,
                                REPLICAS))  # fmt: skip
            points = tuple((j, k) for j, ks in THETA_WINDOWS.items() for k in ks)
            found.append(Family(f"{combo.name}/theta", {**fixed, "fleet.fast": THETA_FAST, "agent.t_mem": 20},
                                ("targets.count", "fleet.k"), points, REPLICAS))  # fmt: skip
            found.append(Family(f"{combo.name}/saturation", {**fixed, "fleet.k": 14, "agent.t_mem": 20},
                                ("world.arena",), tuple((a,) for a in SATURATION_ARENAS), REPLICAS))  # fmt: skip
        else:
            found.append(Family(f"{combo.name}/lost", {**fixed, **LOST_CELL}, ("fleet.k",), ((LOST_K,),),
                                LOST_REPLICAS))  # fmt: skip
    return tuple(found)


def run_measured(task: Task) -> dict:
    """`run_task`'s row, with the run's longest stretch without any target seen and its count of gaps (unseen
    stretches of at least GAP steps)."""
    from bob_sim.engine.batch import BatchSimulation
    from bob_sim.scenario.model import scenario_from_dict

    row = run_task(task)
    scenario = scenario_from_dict(task.config)
    sim = BatchSimulation(scenario, replicas=1, first_replica=task.replica)
    sim.advance(scenario.run.steps)
    unseen = sim.win_covered[0, : -(-scenario.run.steps // sim.window)] == 0
    _, longest = longest_unseen(unseen)
    return {**row, "longest_unseen_steps": longest * sim.window, "gaps": gap_count(unseen, GAP // sim.window)}


def gap_count(unseen: np.ndarray, windows: int) -> int:
    """The number of stretches of at least `windows` consecutive unseen windows."""
    count, run = 0, 0
    for empty in unseen:
        run = run + 1 if empty else 0
        count += run == windows
    return count


# analysis


@dataclass(frozen=True)
class Effects:
    """The disagreements' effects at one combination (log ratios, or the boundary's density)."""

    combination: Combination
    split_vs_paper: Estimate  # log Xi(6, 14) / Xi(10, 10)
    split_vs_common: Estimate  # log Xi(6, 14) / Xi of the best common cell (by mean)
    theta_j3_j1: Draws  # log Theta*(J = 3) / Theta*(J = 1)
    peaks: tuple[Peak, Peak]  # J = 1 and J = 3
    saturation: Draws  # the density where Xi reaches 0.99 (0: at or above it everywhere; inf: nowhere)
    lost: tuple[int, int]  # (lost runs, runs) of the lost-run cell
    gaps: tuple[int, int]  # (runs with a gap, runs)


def effects(short_rows: Sequence[Mapping], long_rows: Sequence[Mapping]) -> list[Effects]:
    """Each combination's effects from the 100,000-step rows and the lost-run cell's 400,000-step rows (lost runs
    left out of the means, as in the confirmatory analysis, and counted in the lost-run cell)."""
    short = Pool.of(short_rows, steps=STEPS)
    long = Pool(steps=LOST_STEPS)
    groups = by_configuration(long_rows)
    found = []
    for combo in combinations():
        fixed = dict(combo.overrides)
        split = {cell: short.cell({**fixed, **SPLIT, "fleet.k": cell[0], "fleet.k_fast": cell[1]})
                 for cell in SPLIT_CELLS}  # fmt: skip
        best_common = max(SPLIT_CELLS[1:], key=lambda c: split[c].xi.value)
        theta_fixed = {**fixed, "fleet.fast": THETA_FAST, "agent.t_mem": 20}
        peaks = tuple(
            peak(ks, [short.cell({**theta_fixed, "targets.count": j, "fleet.k": k}) for k in ks])
            for j, ks in THETA_WINDOWS.items()
        )
        cells = [short.cell({**fixed, "fleet.k": 14, "agent.t_mem": 20, "world.arena": a}) for a in SATURATION_ARENAS]
        densities = [50 / a**2 for a in SATURATION_ARENAS][::-1]  # ascending
        ordered = cells[::-1]
        value = crossings(densities, np.array([c.xi.value for c in ordered]), 0.99)[0]
        draws = crossings(densities, np.stack([c.draws[0] for c in ordered], axis=-1), 0.99)
        lost_rows = groups.get(long.key({**fixed, **LOST_CELL, "fleet.k": LOST_K}), [])
        found.append(Effects(
            combo,
            log_ratio(split[(6, 14)].xi, split[(10, 10)].xi),
            log_ratio(split[(6, 14)].xi, split[best_common].xi),
            log_draws(peaks[1].theta) - log_draws(peaks[0].theta),
            peaks,  # type: ignore[arg-type]
            Draws(float(value), draws),
            (sum(is_lost(r, lost_rows) for r in lost_rows), len(lost_rows)),
            (sum(r["gaps"] > 0 for r in lost_rows), len(lost_rows)),
        ))  # fmt: skip
    return found


def main_effect(found: Sequence[Effects], choice: str, measure: str) -> float:
    """The mean of a measure (an attribute's value) at the choice's alternative minus at its default."""
    default, alternative = (label for label, _ in CHOICES[choice])
    values = {label: [getattr(e, measure).value for e in found if e.combination.is_(choice, label)]
              for label in (default, alternative)}  # fmt: skip
    finite = {k: [v for v in vs if math.isfinite(v)] for k, vs in values.items()}
    return float(np.mean(finite[alternative]) - np.mean(finite[default]))


def persists(found: Effects) -> dict[str, bool | None]:
    """Whether each disagreement with the paper holds at this combination (True), is gone (False: the paper's
    reading holds within its band) or cannot be told (None), by the confirmatory thresholds."""

    def beyond(quantity, threshold: float) -> bool | None:
        low, high = quantity.interval()
        return True if low > threshold else False if high < threshold else None

    saturation_low, saturation_high = found.saturation.interval()
    paper_low = PAPER_HIGH / math.exp(FACTOR)
    saturation = True if saturation_high < paper_low else False if saturation_low >= paper_low else None
    return {
        "split-k": beyond(found.split_vs_common, NEGLIGIBLE),
        "theta*": beyond(found.theta_j3_j1, SAME),
        "saturation": saturation,
    }


def wilson(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson 95% interval of a proportion."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


def table(found: Sequence[Effects]) -> list[str]:
    """One row per combination: the effects with their intervals, the lost runs and the gaps."""
    header = ["free motion", "counter", "update order", "c, omega", "(6,14) vs (10,10)", "(6,14) vs best common",
              "Theta*(J=3) / Theta*(J=1)", "k* J=1, J=3", "saturation boundary (Xi = 0.99)",
              f"lost runs ({LOST_STEPS:,} steps)", f"runs with a gap >= {GAP:,} steps"]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for e in found:
        k1, k3 = (p.location.value for p in e.peaks)
        lines.append("| " + " | ".join([
            *e.combination.labels, percent(e.split_vs_paper), percent(e.split_vs_common), percent(e.theta_j3_j1),
            f"{k1:.1f}, {k3:.1f}", _density(e.saturation), f"{e.lost[0]} of {e.lost[1]}", f"{e.gaps[0]} of {e.gaps[1]}",
        ]) + " |")  # fmt: skip
    return lines


def _density(boundary: Draws) -> str:
    def text(value: float) -> str:
        return {0.0: "below the grid", math.inf: "above the grid"}.get(value, f"{value:.3g}")

    low, high = boundary.interval()
    return f"{text(boundary.value)} [{text(low)}, {text(high)}]"


def main_effects(found: Sequence[Effects]) -> list[str]:
    """Each choice's main effect (its alternative's mean minus its default's, over the other choices) on each
    effect: a table in percentage points of the log ratio (the saturation boundary: in log density)."""
    measures = {"(6,14) vs best common": "split_vs_common", "Theta*(J=3) / Theta*(J=1)": "theta_j3_j1"}
    header = ["choice (default -> alternative)", *measures, "log saturation boundary", "lost runs", "gap runs"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for choice, ((default, _), (alternative, _)) in CHOICES.items():
        cells = [f"{100 * main_effect(found, choice, m):+.1f} points" for m in measures.values()]
        logs = {label: [math.log(e.saturation.value) for e in found if e.combination.is_(choice, label)
                        and 0 < e.saturation.value < math.inf] for label in (default, alternative)}  # fmt: skip
        cells.append(f"{np.mean(logs[alternative]) - np.mean(logs[default]):+.2f}" if all(logs.values()) else "-")
        for attribute in ("lost", "gaps"):
            pooled = {label: [sum(getattr(e, attribute)[i] for e in found if e.combination.is_(choice, label))
                              for i in (0, 1)] for label in (default, alternative)}  # fmt: skip
            cells.append(" -> ".join(f"{a} of {n}" for a, n in pooled.values()))
        lines.append(f"| {choice} ({default} -> {alternative}) | " + " | ".join(cells) + " |")
    return lines


DISAGREEMENTS = {
    "split-k": "(6, 14) beats the best common k by more than 2% (the paper: no differentiated k does)",
    "theta*": "Theta* at J = 3 exceeds Theta* at J = 1 by more than 10% (the paper: the same whatever J)",
    "saturation": "the saturation boundary lies below half the paper's 1 agent per unit area",
}


def decisions(found: Sequence[Effects]) -> list[str]:
    """For each disagreement: at how many combinations it holds, is gone or cannot be told, and whether it belongs
    to one choice (gone exactly where that choice takes its alternative) or survives all of them; then the lost
    runs by free motion."""
    lines = []
    for key, what in DISAGREEMENTS.items():
        held = [persists(e)[key] for e in found]
        gone = [e.combination for e, h in zip(found, held, strict=True) if h is False]
        text = (f"- **{key}**: {what}. Holds at {held.count(True)} of {len(found)} combinations, gone at "
                f"{held.count(False)}, undecided at {held.count(None)}.")  # fmt: skip
        if held.count(True) == len(found):
            text += " It survives every combination of the four choices: it is not a modelling choice's."
        else:
            owners = [choice for choice, (_, (alternative, _)) in CHOICES.items()
                      if gone and all(c.is_(choice, alternative) for c in gone)]  # fmt: skip
            if owners:
                text += f" Where it is gone, {' and '.join(owners)} take the reference code's or paper's value."
            text += " Gone at: " + ("; ".join(c.name for c in gone) if gone else "none") + "."
        lines.append(text)
    for label in ("straight", "waypoint"):
        mine = [e for e in found if e.combination.is_("free motion", label)]
        lost, runs = sum(e.lost[0] for e in mine), sum(e.lost[1] for e in mine)
        gaps = sum(e.gaps[0] for e in mine)
        low, high = wilson(lost, runs)
        g_low, g_high = wilson(gaps, runs)
        share = f"{100 * lost / runs:.1f}% [{100 * low:.1f}%, {100 * high:.1f}%]" if runs else "-"
        lines.append(f"- **lost runs, {label} free motion** (45 BoB-1 + 5 BoB-0, J = 1, k = {LOST_K}, "
                     f"{LOST_STEPS:,} steps, over the other choices' 8 combinations): {lost} of {runs} lost "
                     f"({share}); {gaps} of {runs} with an unseen stretch of at least {GAP:,} steps "
                     f"({100 * g_low:.1f}% to {100 * g_high:.1f}%).")  # fmt: skip
    return lines


def plot(found: Sequence[Effects], path: Path) -> None:
    """The three disagreements' effects at each of the 16 combinations, with 95% intervals and the band the
    paper's reading allows."""
    from bob_sim.experiments import plots

    panels = (
        ("(6,14) vs best common k (log ratio)", lambda e: e.split_vs_common, (-NEGLIGIBLE, NEGLIGIBLE)),
        ("Θ*(J=3) / Θ*(J=1) (log ratio)", lambda e: e.theta_j3_j1, (-SAME, SAME)),
        ("saturation boundary (agents per unit area)", lambda e: e.saturation,
         (PAPER_HIGH / math.exp(FACTOR), PAPER_HIGH * math.exp(FACTOR))),
    )  # fmt: skip
    figure, axes = plots.canvas(3, "The disagreements at each combination of the modelling choices (95% CI; "
                                "grey: the paper's reading)", width=4.2, height=5.5)  # fmt: skip
    ys = np.arange(len(found))[::-1]
    for ax, (label, get, band) in zip(axes, panels, strict=True):
        ax.axvspan(*band, color="grey", alpha=0.25)
        for y, e in zip(ys, found, strict=True):
            quantity = get(e)
            low, high = quantity.interval()
            value = quantity.value
            finite = [v for v in (low, value, high) if math.isfinite(v) and v > 0] if "boundary" in label else None
            if finite == []:
                continue
            colour = "tab:green" if e.combination.is_("free motion", "waypoint") else "tab:blue"
            ax.plot([low, high], [y, y], color=colour)
            ax.plot([value], [y], marker="o", markersize=4, color=colour)
        ax.set(xlabel=label)
        if "boundary" in label:
            ax.set_xscale("log")
    axes[0].set_yticks(ys, [e.combination.name for e in found], fontsize=6)
    for ax in axes[1:]:
        ax.set_yticks(ys, [""] * len(found))
    plots.save(figure, path)


def section(found: Sequence[Effects], about: Mapping, figures: str) -> str:
    """The report's factorial section."""
    from bob_sim.experiments.report import wrap

    intro = wrap(
        f"The four choices where the paper and its reference code differ ([model.md](model.md), sections 3 and 4), "
        f"crossed (16 combinations: free motion straight or "
        f"waypoint, counter leaky or strict, update synchronous or sequential, (c, omega) = (0.5, 1) or "
        f"(2, 2); the project's defaults first), at the cells of this report's disagreements with the paper "
        f"and at a cell that loses runs (`bob-sim factorial run`, `bob_sim.experiments.factorial`). Seed "
        f"{SEED}; {REPLICAS} replicas of {STEPS:,} steps per cell, {LOST_REPLICAS} of {LOST_STEPS:,} at the "
        f"lost-run cell; {about['runs']:,} runs, {about['cpu_s'] / 3600:.1f} core-hours, code "
        f"{', '.join(about['versions'])}. Lost runs are left out of the means, as in the confirmatory "
        f"analysis. Exploratory: looked at once, not pre-registered."
    )
    lines = [
        "## factorial: the modelling choices where the paper and its reference code differ",
        "",
        intro,
        "",
        f"![factorial]({figures}/factorial.png)",
        "",
        *decisions(found),
        "",
        *table(found),
        "",
        "Main effects (each choice's alternative minus its default, averaged over the other choices):",
        "",
        *main_effects(found),
        "",
    ]
    return "\n".join(lines)
