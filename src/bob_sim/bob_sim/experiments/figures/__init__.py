"""The registry of `bob-sim reproduce`: every figure, in the paper's order. A figure is one module here."""

from bob_interfaces.validation import ParameterError
from bob_sim.experiments.figure import Figure
from bob_sim.experiments.figures import (
    adaptive,
    density,
    fast_proportion,
    k_sweep,
    memory,
    memory_speed,
    sea,
    sea_k,
    split_k,
    theta_xi,
)

FIGURES: tuple[Figure, ...] = (
    k_sweep.FIGURE,
    theta_xi.FIGURE,
    memory.FIGURE,
    fast_proportion.FIGURE,
    density.FIGURE,
    memory_speed.FIGURE,
    split_k.FIGURE,
    sea.FIGURE,
    sea_k.FIGURE,
    adaptive.FIGURE,
)


def names() -> list[str]:
    return [f.name for f in FIGURES]


def select(name: str) -> list[Figure]:
    """The figure called `name`, or every figure for 'all'."""
    if name == "all":
        return list(FIGURES)
    for figure in FIGURES:
        if figure.name == name:
            return [figure]
    raise ParameterError("--figure", name, "one of " + ", ".join([*names(), "all"]))
