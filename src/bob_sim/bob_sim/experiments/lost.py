"""Lost runs: replicas far below the other replicas of their point.

A run of the evasive model can lose its target for a long stretch: every buoy has lost it, the swarm has
frozen into its static lattice, and the target runs a straight line through a gap of it, so nothing sees it
until the line drifts into a buoy's reach, or for the rest of the run (docs/LOST-RUNS.md). Such a run's Xi
is its point's times the share of the run it was not lost. The report names these runs, because one of them
moves a mean of 10 replicas by several hundredths.
Nothing here runs a simulation or touches a file.
"""

import statistics
from collections.abc import Iterable, Mapping, Sequence
from typing import NamedTuple

LOST_SHARE = 0.75  # a run below this share of its point's median Xi is lost
FLOOR = 0.1  # points with a median Xi below this are at the random-encounter floor, where no run is "lost"


class LostRun(NamedTuple):
    row: Mapping
    median: float  # of its point's Xi


def lost_runs(rows: Iterable[Mapping], keys: Sequence[str]) -> list[LostRun]:
    """The rows whose Xi is below LOST_SHARE of the median Xi of their point (same values of `keys`), at points
    above the FLOOR, in the order of the rows."""
    groups: dict[tuple, list[Mapping]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    medians = {point: statistics.median(r["xi"] for r in members) for point, members in groups.items()}
    return [
        LostRun(row, medians[point])
        for point, members in groups.items()
        for row in members
        if medians[point] >= FLOOR and row["xi"] < LOST_SHARE * medians[point]
    ]
