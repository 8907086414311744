"""What the confirmatory run runs, and the thresholds its tests use: all fixed before any confirmatory row exists.

Every curve's peak window was chosen on the exploratory rows (seed 0) by one rule: the confirmatory grid's x
values at which the exploratory mean Xi is at least WINDOW_SHARE of that curve's exploratory maximum. The windows
are written out below, so the rule is not re-applied to the confirmatory rows.

Effects are relative: a difference of two Xi or Theta values is the log of their ratio (0.02 is 2%), so one
band means the same near the random-encounter floor (Xi 0.04) as near saturation (Xi 0.99).
"""

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from bob_sim.experiments.figure import PAPER_STEPS

SEED = 33  # the confirmatory seed: the exploratory rows used seed 0 (replicas 0.., fresh 1000.., split-k 2000..)
STEPS = PAPER_STEPS  # every run, as in the paper
REPLICAS = 10  # replicas of a point unless its family says otherwise
SCENARIO = "evasive"
WINDOW_SHARE = 0.9  # the window rule (applied to the exploratory means only)

# Thresholds, as log ratios.
NEGLIGIBLE = math.log(1.02)  # a difference of Xi or Theta a "supported" effect must exceed
SAME = math.log(1.10)  # two Xi or Theta values "match" / "stay the same" within this
LOCATION_SHIFT = math.log(1.05)  # a shift of an optimum's location (k*, t_mem*) a "supported" fall must exceed
LOCATION_SAME = math.log(1.5)  # two optimum locations "do not change" within this
FACTOR = math.log(2.0)  # a phase boundary is "at about" the paper's value within this factor

# The paper's numbers and the project's reading of its words.
LOW_XI, SATURATED = 0.1, 0.99  # "cannot track": Xi below LOW_XI; "tracked constantly": Xi at least SATURATED
PAPER_LOW, PAPER_HIGH = 0.03, 1.0  # the paper's phase boundaries, agents per unit area
LITTLE = 5  # "a little memory": half of the gain by this t_mem
LONGEST = 50  # the longest memory of the paper's sweep

K_GRID = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18, 20, 25, 32, 40, 49)
MEMORY_GRID = (0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 17, 20, 26, 35, 50)
SPEED_GRID = (2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 17, 20, 26, 35, 50)
LINE_FAST = (0, 6, 10, 15, 20, 26, 30, 36, 40, 45, 50)  # fast agents of 50 on the k = 12 line
LINE_K = 12
ARENAS = (4.0, 4.87, 5.92, 7.21, 8.77, 10.68, 12.99, 15.81, 19.24, 23.41, 28.49, 34.67, 42.19, 51.34, 62.48, 76.03,
          92.53, 112.6, 137.02, 166.74, 202.91, 246.93, 300.49, 365.68, 445.0)  # fmt: skip
SMALL_ARENAS = tuple(a for a in ARENAS if 4.87 <= a <= 42.19)  # those the smaller swarms need (see `density`)
SPEEDS = (0.1, 0.15, 0.2, 0.26)
DIAGONAL = (8, 10, 12, 14, 16, 18, 20, 22, 24)  # split-k's common k
# The exploratory grid's best cells with k_s != k_f.
DIFFERENTIATED = ((6, 10), (6, 12), (6, 14), (6, 16), (8, 12), (8, 16), (10, 14))

# The peak windows (x values of each curve), from the exploratory means by the WINDOW_SHARE rule.
K_WINDOWS = {  # (fast agents, J) -> k, the k sweep (t_mem = 20)
    (0, 1): (10, 11, 12, 14, 16, 18, 20, 25),
    (0, 2): (7, 8, 9, 10, 11, 12, 14, 16),
    (0, 3): (6, 7, 8, 9, 10, 11, 12),
    (45, 1): (6, 7, 8, 9, 10, 11, 12, 14, 16, 18),
    (45, 2): (6, 7, 8, 9, 10, 11, 12),
    (45, 3): (5, 6, 7, 8, 9),
    (15, 1): (8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20),  # Figure 2 and the fast-proportion curves
    (15, 2): (6, 7, 8, 9, 10, 11, 12, 13, 14),
    (15, 3): (5, 6, 7, 8, 9, 10, 11),
    (30, 1): (7, 8, 9, 10, 11, 12, 14, 16),
}
THETA_XI_REPLICAS = 20  # Figure 2's curves: its claim (the same Theta* whatever J) is one of the disagreements
PEAK_REPLICAS = 20  # the J = 1 windows of the fast-proportion curves (0, 30, 45 fast): Theta* across compositions
MEMORY_WINDOWS = {  # fast agents -> t_mem (k = 14, J = 1)
    0: (6, 7, 8, 10, 12, 14, 17, 20),
    15: (5, 6, 7, 8, 10, 12, 14, 17, 20),
}
SPEED_WINDOWS = {  # v_max of a homogeneous swarm -> t_mem (k = 14); 0.1 is the memory figure's 50 BoB-0
    0.1: MEMORY_WINDOWS[0],
    0.15: (6, 7, 8, 10, 12, 14, 17, 20, 26),
    0.2: (4, 5, 6, 7, 8, 10, 12, 14, 17, 20, 26),
    0.26: SPEED_GRID,
}
SPLIT_REPLICAS = 20
SPEED_REPLICAS = 20  # the faster homogeneous swarms: their peaks are the flattest of the design
DENSITY_SWARMS = ((50, 0), (40, 10), (30, 10))  # (agents, of which fast)


@dataclass(frozen=True)
class Family:
    """Runs that share their fixed overrides: `points` of `keys`, each with `replicas` replicas."""

    name: str
    fixed: Mapping[str, object]
    keys: tuple[str, ...]
    points: tuple[tuple, ...]
    replicas: int = REPLICAS

    def overrides(self, point: tuple) -> dict[str, object]:
        return {**self.fixed, **dict(zip(self.keys, point, strict=True))}


def _k_points(curves: Iterable[tuple[int, int]], every: bool) -> tuple[tuple, ...]:
    """(fast, J, k) of each curve's window, and with `every` of the whole K_GRID."""
    return tuple(sorted({(f, j, k) for f, j in curves for k in (*K_WINDOWS[(f, j)], *(K_GRID if every else ()))}))


def families() -> tuple[Family, ...]:
    """The confirmatory run, in the order it runs (the paper's disagreements first)."""
    t20 = {"agent.t_mem": 20}
    split = {"fleet.agents": 40, "fleet.fast": 10, "agent.t_mem": 20}
    cells = sorted({*((k, k) for k in DIAGONAL), *DIFFERENTIATED})
    return (
        Family("split-k", split, ("fleet.k", "fleet.k_fast"), tuple(cells), SPLIT_REPLICAS),
        Family("peaks", t20, ("fleet.fast", "targets.count", "fleet.k"),
               _k_points([(0, 1), (30, 1), (45, 1)], every=False), PEAK_REPLICAS),
        Family("theta-xi", t20, ("fleet.fast", "targets.count", "fleet.k"),
               _k_points([(15, 1), (15, 2), (15, 3)], every=False), THETA_XI_REPLICAS),
        Family("density", {"fleet.k": 14, "agent.t_mem": 20}, ("fleet.agents", "fleet.fast", "world.arena"),
               tuple((n, f, a) for n, f in DENSITY_SWARMS for a in (ARENAS if n == 50 else SMALL_ARENAS))),
        Family("k-sweep", t20, ("fleet.fast", "targets.count", "fleet.k"),
               _k_points([(f, j) for f in (0, 45) for j in (1, 2, 3)], every=True)),
        Family("fast-proportion", t20, ("fleet.fast", "targets.count", "fleet.k"),
               tuple((f, 1, LINE_K) for f in LINE_FAST)),
        Family("memory", {"fleet.k": 14}, ("fleet.fast", "agent.t_mem"),
               tuple((f, t) for f in (0, 15) for t in sorted({*MEMORY_GRID, *MEMORY_WINDOWS[f]}))),
        Family("memory-speed", {"fleet.fast": 0, "fleet.k": 14, "targets.speed": 0.3}, ("fleet.v_slow", "agent.t_mem"),
               tuple((v, t) for v in SPEEDS[1:] for t in SPEED_WINDOWS[v]), SPEED_REPLICAS),
    )  # fmt: skip
