"""The paper's memory x speed figure: homogeneous swarms of several v_max over t_mem, k = 14, v_o = 0.3.

The paper reads from it that the optimum memory length does not change with the agents' maximum speed, so a
strategy with different memory lengths for fast and slow agents would not help.
"""

from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import optima
from bob_sim.experiments.claims import alike, claim, table
from bob_sim.experiments.figure import PAPER_STEPS, QUICK_STEPS, Data, Figure, Settings, grid
from bob_sim.experiments.figures.memory import FULL_MEMORY, plot_curves

SPEEDS = [0.1, 0.15, 0.2, 0.26]  # homogeneous v_max (units per step)
QUICK_MEMORY = [0, 1, 2, 5, 10, 20, 30, 50]
MARGIN = 5  # steps: optimum memory lengths this close count as the same


class Point(NamedTuple):
    speed: float  # v_max of every agent
    t_mem: int


def curve(point: Point) -> float:
    return point.speed


Result = optima.Optimised[float, Point]


def label(speed: float) -> str:
    return f"v_max = {speed} units/step"


def check(data: Data[Point]) -> Result:
    best = optima.optima(data, curve, "t_mem")
    result = Result(best=best)
    result.table = table(["v_max", *optima.HEADER], ([v, *optima.row(o)] for v, o in best.items()))
    result.claims.append(
        claim(
            f"The optimum memory length does not change with the agents' maximum speed (within ±{MARGIN} steps).",
            alike({f"v={v}": o.location for v, o in best.items()}, MARGIN),
            "t_mem* per v_max: " + ", ".join(f"{v}: {o.location.value:g}" for v, o in best.items()),
        )
    )
    return result


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    plot_curves(data, result.best, title, path, label)


FIGURE = Figure(
    name="memory-speed",
    title="Memory x speed: homogeneous swarms of several v_max, k = 14, v_o = 0.3",
    point=Point,
    keys=("fleet.v_slow", "agent.t_mem"),
    fixed={"fleet.fast": 0, "fleet.k": 14, "targets.speed": 0.3},
    full=Settings(PAPER_STEPS, tuple(grid(Point, SPEEDS, FULL_MEMORY))),
    quick=Settings(QUICK_STEPS, tuple(grid(Point, SPEEDS, QUICK_MEMORY))),
    check=check,
    plot=plot,
    held_out=optima.best_of_each(curve),
)
