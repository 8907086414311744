"""The figures of `bob-sim reproduce`: one PNG per experiment from its aggregated points.

Curves are replica means with a band of ± one standard error. Figures are built on
`matplotlib.figure.Figure` with the Agg canvas; no pyplot state is touched.
"""

import textwrap
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bob_sim.experiments.analysis import Estimate, series, where
from bob_sim.experiments.claims import PAPER_HIGH_DENSITY, PAPER_LOW_DENSITY, Findings, composition, density

DPI = 80
XI = "tracking performance Ξ (fraction)"
THETA = "engagement ratio Θ (fraction)"
K = "neighbours k"
T_MEM = "memory length t_mem (steps)"
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def band(ax: Axes, xs: list, estimates: list[Estimate], **style) -> None:
    """A mean line with a ± one standard error band."""
    mean = np.array([e.mean for e in estimates])
    se = np.array([e.spread for e in estimates])
    (line,) = ax.plot(xs, mean, marker="o", markersize=3, **style)
    ax.fill_between(xs, mean - se, mean + se, color=line.get_color(), alpha=0.2, linewidth=0)


def mark(ax: Axes, xs: list, estimates: list[Estimate], at: object, colour: str) -> None:
    """A star on the curve's point at x = `at` (an optimum)."""
    ax.plot(
        [at],
        [estimates[xs.index(at)].mean],
        marker="*",
        markersize=12,
        color=colour,
        markeredgecolor="black",
        linestyle="none",
    )


def theta_xi(ax: Axes, theta: list[Estimate], xi: list[Estimate], **style) -> None:
    """Xi against Theta along a curve, with error bars of ± one standard error on both."""
    means = ([e.mean for e in theta], [e.mean for e in xi])
    spreads = {"xerr": [e.spread for e in theta], "yerr": [e.spread for e in xi]}
    ax.errorbar(*means, **spreads, marker="o", markersize=3, linewidth=0.8, elinewidth=0.6, **style)


def _figure(columns: int, title: str, width: float = 4.3) -> tuple[Figure, list[Axes]]:
    figure = Figure(figsize=(width * columns, 4.0), layout="constrained")
    FigureCanvasAgg(figure)
    axes = [figure.add_subplot(1, columns, i + 1) for i in range(columns)]
    figure.suptitle(textwrap.fill(title, int(11 * width * columns)), fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3)
    return figure, axes


def _save(figure: Figure, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI)


def plot_k_sweep(points: list[dict], found: Findings, title: str, path: Path) -> None:
    figure, (theta_ax, xi_ax, tx_ax) = _figure(3, title)
    fasts = sorted({p["fleet.fast"] for p in points})
    for j_index, j in enumerate(sorted({p["targets.count"] for p in points})):
        for fast in fasts:
            curve = where(points, {"fleet.fast": fast, "targets.count": j})
            colour, style = COLOURS[j_index], "-" if fast else "--"
            label = f"J={j}, {composition(fast)}"
            xs, xi = series(curve, "fleet.k")
            _, theta = series(curve, "fleet.k", "theta")
            band(xi_ax, xs, xi, color=colour, linestyle=style, label=label)
            band(theta_ax, xs, theta, color=colour, linestyle=style)
            mark(xi_ax, xs, xi, found.marks["optima"][f"{fast},{j}"], colour)
            theta_xi(tx_ax, theta, xi, color=colour, linestyle=style)
    xi_ax.set(xlabel=K, ylabel=XI)
    theta_ax.set(xlabel=K, ylabel=THETA)
    tx_ax.set(xlabel=THETA, ylabel=XI, title="Θ-Ξ (k grows along each curve)")
    xi_ax.legend(fontsize=7)
    _save(figure, path)


def plot_memory(points: list[dict], found: Findings, title: str, path: Path) -> None:
    _plot_memory_curves(points, found, title, path, "fleet.fast", composition, dashed=lambda fast: not fast)


def plot_fast_proportion(points: list[dict], found: Findings, title: str, path: Path) -> None:
    figure, (line_ax, k_ax, tx_ax) = _figure(3, title)
    line = where(points, {"fleet.k": 12})
    for metric, label, colour in (("xi", "Ξ", "tab:red"), ("theta", "Θ", "tab:blue")):
        xs, estimates = series(line, "fleet.fast", metric)
        band(line_ax, xs, estimates, color=colour, label=label)
    line_ax.set(xlabel="fast BoB-1 agents of 50", ylabel="Ξ and Θ (fractions)", title="k = 12")
    line_ax.legend(fontsize=8)
    for index, key in enumerate(found.marks):
        fast = int(key)
        curve = where(points, {"fleet.fast": fast})
        xs, xi = series(curve, "fleet.k")
        _, theta = series(curve, "fleet.k", "theta")
        colour = COLOURS[index % len(COLOURS)]
        band(k_ax, xs, xi, color=colour, label=composition(fast))
        mark(k_ax, xs, xi, found.marks[key], colour)
        theta_xi(tx_ax, theta, xi, color=colour)
    k_ax.set(xlabel=K, ylabel=XI, title="Ξ(k) per composition, k* starred")
    k_ax.legend(fontsize=7)
    tx_ax.set(xlabel=THETA, ylabel=XI, title="Θ-Ξ (k grows along each curve)")
    _save(figure, path)


def plot_density(points: list[dict], found: Findings, title: str, path: Path) -> None:
    figure, (xi_ax, theta_ax) = _figure(2, title)
    for index, key in enumerate(found.marks["phases"]):
        agents, fast = (int(v) for v in key.split(","))
        curve = sorted(where(points, {"fleet.agents": agents, "fleet.fast": fast}), key=density)
        xs = [density(p) for p in curve]
        colour = COLOURS[index]
        for ax, metric in ((xi_ax, "xi"), (theta_ax, "theta")):
            estimates = [Estimate(p[f"{metric}_mean"], p[f"{metric}_se"]) for p in curve]
            band(ax, xs, estimates, color=colour, label=composition(fast, agents))
        for boundary in found.marks["phases"][key]:
            if boundary is not None:
                xi_ax.axvline(boundary, color=colour, linewidth=0.8, linestyle=":")
    for ax, label in ((xi_ax, XI), (theta_ax, THETA)):
        ax.set_xscale("log")
        ax.set(xlabel="density N / L² (agents per unit area)", ylabel=label)
        for paper in (PAPER_LOW_DENSITY, PAPER_HIGH_DENSITY):
            ax.axvline(paper, color="grey", linewidth=1.5, alpha=0.5)
    xi_ax.set_title("dotted: detected Ξ = 0.1 and 0.9 crossings; grey: the paper's", fontsize=8)
    xi_ax.legend(fontsize=8)
    _save(figure, path)


def plot_memory_speed(points: list[dict], found: Findings, title: str, path: Path) -> None:
    _plot_memory_curves(points, found, title, path, "fleet.v_slow", lambda v: f"v_max = {v} units/step")


def _plot_memory_curves(
    points: list[dict],
    found: Findings,
    title: str,
    path: Path,
    group: str,
    label: Callable[[object], str],
    dashed: Callable[[object], bool] = lambda _: False,
) -> None:
    """Xi(t_mem) and Theta(t_mem), one curve per value of `group`, the optimum t_mem starred."""
    figure, (xi_ax, theta_ax) = _figure(2, title)
    for index, value in enumerate(sorted({p[group] for p in points})):
        curve = where(points, {group: value})
        xs, xi = series(curve, "agent.t_mem")
        _, theta = series(curve, "agent.t_mem", "theta")
        style = {"color": COLOURS[index], "linestyle": "--" if dashed(value) else "-", "label": label(value)}
        band(xi_ax, xs, xi, **style)
        band(theta_ax, xs, theta, **style)
        mark(xi_ax, xs, xi, found.marks[f"{value}"], COLOURS[index])
    xi_ax.set(xlabel=T_MEM, ylabel=XI)
    theta_ax.set(xlabel=T_MEM, ylabel=THETA)
    xi_ax.legend(fontsize=8)
    _save(figure, path)


def plot_split_k(points: list[dict], found: Findings, title: str, path: Path) -> None:
    figure, (heat_ax, profile_ax) = _figure(2, title, width=5.0)
    ks = sorted({p["fleet.k"] for p in points})
    kf = sorted({p["fleet.k_fast"] for p in points})
    grid = np.full((len(kf), len(ks)), np.nan)
    for p in points:
        grid[kf.index(p["fleet.k_fast"]), ks.index(p["fleet.k"])] = p["xi_mean"]
    image = heat_ax.imshow(grid, origin="lower", cmap="viridis", aspect="auto")
    heat_ax.set_xticks(range(len(ks)), [str(k) for k in ks])
    heat_ax.set_yticks(range(len(kf)), [str(k) for k in kf])
    best = found.marks["optimum"]
    heat_ax.plot(
        [ks.index(best[0])],
        [kf.index(best[1])],
        marker="*",
        markersize=14,
        color="white",
        markeredgecolor="black",
        linestyle="none",
    )
    heat_ax.set(
        xlabel="k_s: neighbours of the 30 slow agents",
        ylabel="k_f: neighbours of the 10 fast agents",
        title="mean Ξ, optimum starred",
    )
    figure.colorbar(image, ax=heat_ax, label="Ξ")
    shown = ks if len(ks) <= len(COLOURS) else ks[:: max(1, len(ks) // len(COLOURS))][: len(COLOURS)]
    for index, k_s in enumerate(shown):
        xs, xi = series(where(points, {"fleet.k": k_s}), "fleet.k_fast")
        band(profile_ax, xs, xi, color=COLOURS[index], label=f"k_s = {k_s}")
    profile_ax.set(xlabel="k_f (neighbours)", ylabel=XI, title="Ξ(k_f) for each k_s, ± 1 SE")
    profile_ax.legend(fontsize=7)
    _save(figure, path)


PLOTS: dict[str, Callable[[list[dict], Findings, str, Path], None]] = {
    "k-sweep": plot_k_sweep,
    "memory": plot_memory,
    "fast-proportion": plot_fast_proportion,
    "density": plot_density,
    "memory-speed": plot_memory_speed,
    "split-k": plot_split_k,
}
