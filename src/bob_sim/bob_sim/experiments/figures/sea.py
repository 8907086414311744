"""Beyond the paper (docs/model.md section 9): Xi and Theta against the radio's range, the loss of beacons, the
noise of the own position and the probability of detection, one at a time from the ideal sea, for 50
BoB-0 and for 15 BoB-1 + 35 BoB-0 (k = 14, t_mem = 20, J = 1).

The claims are the expectations a deployment would start from: each degradation costs tracking.
"""

from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import plots
from bob_sim.experiments.claims import Findings, claim, composition, fmt, rising, table
from bob_sim.experiments.figure import QUICK_STEPS, Cell, Data, Figure, Settings

SEA_STEPS = 100_000  # a quarter of the paper's runs: 60 points of a sea each cost more than an ideal one
SWARMS = [0, 15]
RANGES = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0]  # and unlimited
LOSSES = [0.1, 0.3, 0.5, 0.7, 0.9]
SIGMAS = [0.1, 0.25, 0.5, 1.0, 2.0]
DETECTIONS = [0.9, 0.7, 0.5, 0.3]


class Point(NamedTuple):
    fast: int  # BoB-1 agents among the 50
    radio_range: float | None  # None: unlimited
    loss: float
    pose_sigma: float
    p_detect: float


IDEAL = {"radio_range": None, "loss": 0.0, "pose_sigma": 0.0, "p_detect": 1.0}


class Axis(NamedTuple):
    field: str
    values: list  # from the ideal sea outward
    label: str
    falls: str  # the claim's words


AXES = (
    Axis("radio_range", [None, *reversed(RANGES)], "radio range r_c (model units)", "shrinks"),
    Axis("loss", [0.0, *LOSSES], "beacon loss p", "rises"),
    Axis("pose_sigma", [0.0, *SIGMAS], "own-position noise σ_p (model units)", "rises"),
    Axis("p_detect", [1.0, *DETECTIONS], "detection probability", "falls"),
)


def points() -> tuple[Point, ...]:
    found = {}
    for fast in SWARMS:
        for axis in AXES:
            for value in axis.values:
                found[Point(fast, **{**IDEAL, axis.field: value})] = None
    return tuple(found)


def curve(data: Data[Point], fast: int, axis: Axis) -> tuple[list, list[Cell]]:
    """The cells along one axis from the ideal sea outward (the others ideal)."""
    xs, cells = [], []
    for value in axis.values:
        point = Point(fast, **{**IDEAL, axis.field: value})
        if point in data.choice:
            xs.append(value)
            cells.append(data.choice[point])
    return xs, cells


def check(data: Data[Point]) -> Findings:
    found = Findings()
    rows = []
    for axis in AXES:
        tests, numbers = [], []
        for fast in SWARMS:
            xs, cells = curve(data, fast, axis)
            tests += rising([-c.xi for c in cells], xs, composition(fast))  # Xi falls: -Xi rises
            numbers.append(f"{composition(fast)}: Xi {fmt(cells[0].xi)} -> {fmt(cells[-1].xi)}")
            rows += [
                [axis.field, _shown(x), composition(fast), fmt(c.xi), fmt(c.theta)]
                for x, c in zip(xs, cells, strict=True)
            ]
        found.claims.append(
            claim(f"Xi falls as the {axis.label.split(' (')[0]} {axis.falls}.", tests, "; ".join(numbers))
        )
    found.details = table(["option", "value", "swarm", "Ξ", "Θ"], rows)
    return found


def _shown(value: object) -> str:
    return "unlimited" if value is None else f"{value:g}"


def plot(data: Data[Point], found: Findings, title: str, path: Path) -> None:
    """Xi (solid) and Theta (dotted) along each option; on the range axis the unlimited range, which has no place
    on it, is a horizontal line at its value for each swarm."""
    figure, axes = plots.canvas(4, title, width=3.6)
    for ax, axis in zip(axes, AXES, strict=True):
        for index, fast in enumerate(SWARMS):
            xs, cells = curve(data, fast, axis)
            colour = plots.COLOURS[index]
            if axis.field == "radio_range":
                for cell, style in ((cells[0].xi, "--"), (cells[0].theta, (0, (1, 3)))):
                    ax.axhline(cell.value, color=colour, linewidth=0.8, linestyle=style)
                xs, cells = xs[1:], cells[1:]  # the unlimited range is the first value
            plots.band(ax, xs, [c.xi for c in cells], color=colour, label=composition(fast))
            plots.band(ax, xs, [c.theta for c in cells], color=colour, linestyle=":")
        ax.set(xlabel=axis.label, ylabel="Ξ (solid), Θ (dotted)")
        if axis.field == "radio_range":
            ax.set_xscale("log")
            ax.set_title("horizontal lines: no range limit", fontsize=8)
    axes[1].legend(fontsize=7, loc="lower left")
    plots.save(figure, path)


def no_fresh(_cells) -> list[Point]:
    return []  # nothing is chosen: every value is read where it was measured


FIGURE = Figure(
    name="sea",
    title="A sea that is not ideal: Xi and Theta against radio range, beacon loss, pose noise, detection",
    point=Point,
    keys=("fleet.fast", "radio.range", "radio.loss", "sensing.pose_sigma", "sensing.p_detect"),
    fixed={"fleet.k": 14, "agent.t_mem": 20},
    full=Settings(SEA_STEPS, points()),
    quick=Settings(QUICK_STEPS, points()),
    check=check,
    plot=plot,
    held_out=no_fresh,
)
