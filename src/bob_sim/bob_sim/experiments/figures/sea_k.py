"""Beyond the paper (docs/model.md section 9): how the optimum k* moves with the radio's range and the noise of
the own position, for 50 BoB-0 and for 15 BoB-1 + 35 BoB-0 (t_mem = 20, J = 1).

A limited range caps K_i at the buoys heard, so k then acts mostly through the repulsion strength
a_i = sqrt(pi R^2 / k); the claims ask whether k* stays where the ideal sea has it.
"""

from pathlib import Path
from typing import NamedTuple

from bob_sim.experiments import optima, plots
from bob_sim.experiments.claims import alike, claim, composition, table
from bob_sim.experiments.figure import QUICK_STEPS, Data, Figure, Settings, along
from bob_sim.experiments.figures.sea import SEA_STEPS

SWARMS = [0, 15]
SEAS = [(None, 0.0), (6.0, 0.0), (3.0, 0.0), (None, 0.5), (None, 1.0)]  # (radio range, pose sigma)
K = [2, 4, 6, 8, 10, 12, 14, 17, 20, 25, 30]
MARGIN = 2  # k* this close counts as the same
# Between 12 and 17 a step of 3 is coarser than the margin: two curves peaking near 15.5, with 14 and 17 equal within
# noise, would have k* 14 or 17 at random however many replicas they had. The unlimited-range curves (whose k* the
# pose-noise claims compare) have these too; appended after K, so that earlier rows keep their points.
K_FINE = [13, 15, 16]


class Point(NamedTuple):
    fast: int
    radio_range: float | None  # None: unlimited
    pose_sigma: float
    k: int


class Curve(NamedTuple):
    fast: int
    radio_range: float | None
    pose_sigma: float


GRID = tuple(Point(f, r, s, k) for f in SWARMS for r, s in SEAS for k in K) + tuple(
    Point(f, r, s, k) for f in SWARMS for r, s in SEAS if r is None for k in K_FINE
)


def curve(point: Point) -> Curve:
    return Curve(point.fast, point.radio_range, point.pose_sigma)


def name(c: Curve) -> str:
    sea = "ideal" if c.radio_range is None and not c.pose_sigma else ""
    sea += f"r_c={c.radio_range:g}" if c.radio_range is not None else ""
    sea += f"σ_p={c.pose_sigma:g}" if c.pose_sigma else ""
    return f"{composition(c.fast)}, {sea}"


Result = optima.Optimised[Curve, Point]


def check(data: Data[Point]) -> Result:
    best = optima.optima(data, curve, "k")
    result = Result(best=best)
    result.table = table(["swarm", "sea", *optima.HEADER], ([composition(c.fast), name(c).split(", ")[1],
                         *optima.row(o)] for c, o in best.items()))  # fmt: skip
    for label, kept in (
        ("radio range", lambda c: c.pose_sigma == 0.0),
        ("pose noise", lambda c: c.radio_range is None),
    ):
        for fast in SWARMS:
            chosen = {name(c): o.location for c, o in best.items() if c.fast == fast and kept(c)}
            numbers = "k*: " + ", ".join(f"{n.split(', ')[1]}: {q.value:g}" for n, q in chosen.items())
            text = f"{composition(fast)}: k* does not move with the {label} (within ±{MARGIN})."
            result.claims.append(claim(text, alike(chosen, MARGIN), numbers))
    return result


def plot(data: Data[Point], result: Result, title: str, path: Path) -> None:
    figure, axes = plots.canvas(len(SWARMS), title)
    for ax, fast in zip(axes, SWARMS, strict=True):
        for index, (c, opt) in enumerate((c, o) for c, o in result.best.items() if c.fast == fast):
            xs, cells = along(data.choice, "k", **c._asdict())
            colour = plots.COLOURS[index % len(plots.COLOURS)]
            plots.band(ax, xs, [cell.xi for cell in cells], color=colour, label=name(c).split(", ")[1])
            plots.star(ax, opt.point.k, opt.chosen.xi.value, colour)
            plots.fresh(ax, opt.point.k, opt.fresh.xi, colour)
        ax.set(xlabel=plots.K, ylabel=plots.XI, title=composition(fast))
        ax.legend(fontsize=7)
    plots.save(figure, path)


FIGURE = Figure(
    name="sea-k",
    title="How k* moves with the radio range and the pose noise (t_mem = 20, J = 1)",
    point=Point,
    keys=("fleet.fast", "radio.range", "sensing.pose_sigma", "fleet.k"),
    fixed={"agent.t_mem": 20},
    full=Settings(SEA_STEPS, GRID),
    quick=Settings(QUICK_STEPS, GRID),
    check=check,
    plot=plot,
    held_out=optima.best_of_each(curve),
)
