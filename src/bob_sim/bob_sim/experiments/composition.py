"""The paper's open question: how k* and the balance at it depend on the swarm's composition.

k*(fast agents, J) and Theta*(fast agents, J) for 50 agents of which 0..50 are BoB-1, J = 1, 2, 3, t_mem = 20,
L = 30, 400,000 steps: the smoothed peak of the confirmatory analysis (a quadratic in log k over a window, lost runs
left out), on every exploratory run the project has at those configurations plus new runs (seed 0, replicas 0..)
at the compositions it had no curve for. A curve the project had keeps its pre-registered window
(`confirmatory.design.K_WINDOWS`); a new one gets the grid's k within a factor 0.65..1.6 of the k* interpolated
between its neighbours' (an interval at a window's edge says the window missed the peak).
"""

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bob_sim.experiments import plots
from bob_sim.experiments.confirmatory.design import K_WINDOWS, Family
from bob_sim.experiments.confirmatory.measures import Pool
from bob_sim.experiments.confirmatory.peaks import Peak, peak

COMPOSITIONS = (0, 10, 15, 20, 30, 40, 45, 50)
TARGETS = (1, 2, 3)
K_GRID = (3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18, 20, 22, 25)
WINDOW = (0.65, 1.6)
REPLICAS = 8
SEED = 0
# k* of the curves the exploratory rows have (the smoothed peak on them; PREREGISTRATION.md), to place new windows
KNOWN = {1: {0: 15.1, 15: 11.6, 30: 10.5, 45: 9.8}, 2: {0: 9.8, 15: 8.7, 45: 7.5}, 3: {0: 8.0, 15: 7.5, 45: 6.7}}


def window(fast: int, targets: int) -> tuple[int, ...]:
    """The k window of a curve: its pre-registered one, or one around the k* interpolated from its neighbours."""
    if (fast, targets) in K_WINDOWS:
        return K_WINDOWS[(fast, targets)]
    known = KNOWN[targets]
    guess = float(np.interp(fast, sorted(known), [known[f] for f in sorted(known)]))
    return tuple(k for k in K_GRID if WINDOW[0] * guess <= k <= WINDOW[1] * guess)


def overrides(fast: int, targets: int, k: int) -> dict[str, object]:
    return {"agent.t_mem": 20, "fleet.fast": fast, "targets.count": targets, "fleet.k": k}


def families(pool: Pool) -> tuple[Family, ...]:
    """The runs still needed: every window point the pool has no rows for, REPLICAS replicas each."""
    found = []
    for targets in TARGETS:
        for fast in COMPOSITIONS:
            ks = window(fast, targets)
            missing = tuple((k,) for k in ks if pool.key(overrides(fast, targets, k)) not in pool.cells)
            if missing:
                found.append(Family(f"fast-{fast}-J{targets}", {"agent.t_mem": 20, "fleet.fast": fast,
                                                               "targets.count": targets}, ("fleet.k",), missing,
                                    REPLICAS))  # fmt: skip
    return tuple(found)


@dataclass(frozen=True)
class Curve:
    fast: int
    targets: int
    peak: Peak
    replicas: tuple[int, ...]  # runs per window point (lost ones left out)


def curves(pool: Pool) -> list[Curve]:
    """Every (composition, J)'s smoothed optimum."""
    found = []
    for targets in TARGETS:
        for fast in COMPOSITIONS:
            ks = window(fast, targets)
            cells = [pool.cell(overrides(fast, targets, k)) for k in ks]
            found.append(Curve(fast, targets, peak(ks, cells), tuple(c.replicas for c in cells)))
    return found


def table(found: Sequence[Curve]) -> list[str]:
    lines = ["| BoB-1 of 50 | " + " | ".join(f"k* (J = {j})" for j in TARGETS) + " | "
             + " | ".join(f"Θ* (J = {j})" for j in TARGETS) + " |", "|" + "---|" * (1 + 2 * len(TARGETS))]  # fmt: skip
    by = {(c.fast, c.targets): c for c in found}
    for fast in COMPOSITIONS:
        row = [_interval(by[(fast, j)].peak.location, 1) + (" (edge)" if by[(fast, j)].peak.at_edge() else "")
               for j in TARGETS]  # fmt: skip
        row += [_interval(by[(fast, j)].peak.theta, 3) for j in TARGETS]
        lines.append(f"| {fast} | " + " | ".join(row) + " |")
    return lines


def _interval(quantity, digits: int) -> str:
    low, high = quantity.interval()
    return f"{quantity.value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def plot(found: Sequence[Curve], path: Path) -> None:
    """k* and Theta* against the number of fast agents, one line per J, with 95% intervals."""
    figure, (k_ax, theta_ax) = plots.canvas(2, "The optimum against the composition (50 agents, t_mem = 20)", width=4.5)
    for index, targets in enumerate(TARGETS):
        mine = sorted((c for c in found if c.targets == targets), key=lambda c: c.fast)
        colour = plots.COLOURS[index]
        for ax, attribute in ((k_ax, "location"), (theta_ax, "theta")):
            values = [getattr(c.peak, attribute) for c in mine]
            mid = np.array([v.value for v in values])
            low, high = np.array([v.interval() for v in values]).T
            ax.errorbar([c.fast for c in mine], mid, yerr=[mid - low, high - mid], color=colour, marker="o",
                        markersize=4, capsize=3, label=f"J = {targets}")  # fmt: skip
    k_ax.set(xlabel="fast BoB-1 agents of 50", ylabel="k* (smoothed peak of Ξ)")
    theta_ax.set(xlabel="fast BoB-1 agents of 50", ylabel="Θ at k*")
    for ax in (k_ax, theta_ax):
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    plots.save(figure, path)


def fits(found: Sequence[Curve]) -> Mapping[int, tuple[float, float]]:
    """Per J: the slope and intercept of log k* against the share of fast agents (least squares on the means), a
    one-line summary of how k* moves with the composition."""
    result = {}
    for targets in TARGETS:
        mine = [c for c in found if c.targets == targets]
        share = np.array([c.fast / 50 for c in mine])
        logs = np.array([math.log(c.peak.location.value) for c in mine])
        slope, intercept = np.polyfit(share, logs, 1)
        result[targets] = (float(slope), float(intercept))
    return result


def section(found: Sequence[Curve], about: Mapping, figures: str) -> str:
    """The report's composition section: the answer to the paper's open question."""
    from bob_sim.experiments.report import wrap

    slopes = fits(found)
    trend = "; ".join(f"J = {j}: k* x {math.exp(slope):.2f} from 0 to 50 fast" for j, (slope, _) in slopes.items())
    lines = [
        "## composition: how k* varies with the swarm's composition (the paper's open question)",
        "",
        wrap(
            "k* and Theta at k* for 50 agents of which 0 to 50 are BoB-1, J = 1, 2, 3 (t_mem = 20, L = 30, "
            "400,000 steps), each the smoothed peak of the confirmatory analysis (a quadratic in log k over the "
            "curve's window, lost runs left out; PREREGISTRATION.md), on every exploratory run at those "
            f"configurations and {about['new']:,} new runs (seed {SEED}, `bob-sim composition run`, rows in "
            f"`data/composition/`) where no curve existed. Exploratory. The fit of log k* on the share of fast "
            f"agents: {trend}."
        ),
        "",
        f"![composition]({figures}/composition.png)",
        "",
        *table(found),
        "",
        "(edge): the interval reaches an end of the window, which may not hold the peak.",
        "",
    ]
    return "\n".join(lines)
