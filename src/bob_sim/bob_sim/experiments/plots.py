"""Drawing helpers shared by the figures' plots: curves with 95% bands, optimum stars, Theta-Xi curves.

Figures are built on `matplotlib.figure.Figure` with the Agg canvas; no pyplot state is touched.
"""

import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bob_sim.experiments.statistics import Estimate

DPI = 80
XI = "tracking performance Ξ (fraction)"
THETA = "engagement ratio Θ (fraction)"
K = "neighbours k"
T_MEM = "memory length t_mem (steps)"
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
FRESH_STYLE = {"marker": "D", "markersize": 5, "markeredgecolor": "black", "capsize": 3, "linestyle": "none"}
FRESH_NOTE = "★ chosen optimum; ◆ with bar: its value on fresh replicas (95% CI)"


def band(ax: Axes, xs: Sequence, estimates: Sequence[Estimate], **style) -> None:
    """A mean line with its 95% confidence band."""
    mean = np.array([e.value for e in estimates])
    low, high = np.array([e.interval() for e in estimates]).T
    (line,) = ax.plot(xs, mean, marker="o", markersize=3, **style)
    ax.fill_between(xs, low, high, color=line.get_color(), alpha=0.2, linewidth=0)


def star(ax: Axes, x: object, y: float, colour: str) -> None:
    """A star at (x, y): an optimum chosen on the grid's replicas."""
    ax.plot([x], [y], marker="*", markersize=12, color=colour, markeredgecolor="black", linestyle="none")


def fresh(ax: Axes, x: object, value: Estimate, colour: str) -> None:
    """A diamond with its 95% interval: a held-out cell's value on fresh replicas."""
    ax.errorbar([x], [value.value], yerr=half_widths([value]), **FRESH_STYLE, color=colour)


def fresh_balance(ax: Axes, theta: Estimate, xi: Estimate, colour: str) -> None:
    """A diamond with 95% intervals on both axes: a held-out cell's (Theta, Xi) on fresh replicas."""
    ax.errorbar([theta.value], [xi.value], xerr=half_widths([theta]), yerr=half_widths([xi]), **FRESH_STYLE,
                color=colour)  # fmt: skip


def theta_xi(ax: Axes, theta: Sequence[Estimate], xi: Sequence[Estimate], **style) -> None:
    """Xi against Theta along a curve, with 95% error bars on both."""
    means = ([e.value for e in theta], [e.value for e in xi])
    bars = {"xerr": half_widths(theta), "yerr": half_widths(xi)}
    ax.errorbar(*means, **bars, marker="o", markersize=3, linewidth=0.8, elinewidth=0.6, **style)


def half_widths(estimates: Sequence[Estimate]) -> np.ndarray:
    """(2, n) distances from each mean to the ends of its 95% interval, as error bars want them."""
    means = np.array([e.value for e in estimates])
    low, high = np.array([e.interval() for e in estimates]).T
    return np.vstack([means - low, high - means])


def canvas(columns: int, title: str, width: float = 4.3, height: float = 4.0) -> tuple[Figure, list[Axes]]:
    """A one-row figure of `columns` panels with a wrapped title."""
    figure = Figure(figsize=(width * columns, height), layout="constrained")
    FigureCanvasAgg(figure)
    axes = [figure.add_subplot(1, columns, i + 1) for i in range(columns)]
    figure.suptitle(textwrap.fill(title, int(11 * width * columns)), fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3)
    return figure, axes


def save(figure: Figure, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI)
