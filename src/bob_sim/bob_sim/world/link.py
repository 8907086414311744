"""The radio (docs/model.md section 9.1): which beacons each buoy hears, with a range, seeded loss and delay.

Recipient i hears sender j's beacon of step t only if |x_i - x_j| <= range (true positions at the
start of the step). A beacon in range reaches i with probability 1 - loss, after a delay of 0..delay
steps drawn uniformly; both draws come from i's LINK stream at the sending step (draws 2j and 2j + 1),
so a run's link is reproducible from its seed. A recipient's inbox holds the newest row of each sender
that arrived this step. With no range, loss 0 and delay 0 every live buoy hears every other one at
once: the ideal radio of docs/model.md section 3. How long a recipient uses a held beacon (`max_age`) is
the agent's business (bob_agent.buoy.Buoy).
"""

from collections import defaultdict
from collections.abc import Mapping, Sequence
from typing import TypeVar

import numpy as np

from bob_interfaces.geometry import Point
from bob_interfaces.randomness import StreamKind, stream_id
from bob_sim.scenario.sea import RadioParams
from bob_sim.world import random_arrays

Row = TypeVar("Row")


class LinkLayer:
    """Carries each step's beacons to the buoys in range, perfectly or with seeded loss and delay."""

    def __init__(self, agents: int, key: int, params: RadioParams | None = None) -> None:
        params = params or RadioParams()
        self.agents, self.key, self.params = agents, key, params
        self.perfect = params.loss == 0.0 and params.delay == 0
        self.streams = np.array([stream_id(StreamKind.LINK, i) for i in range(agents)], np.uint64)[:, None]
        self.in_flight: dict[int, dict[int, dict[int, Row]]] = defaultdict(lambda: defaultdict(dict))

    def in_range(self, positions: Sequence[Point]) -> np.ndarray:
        """(recipient, sender) -> whether the sender is within range (squared distances compared)."""
        xy = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        dx = xy[None, :, 0] - xy[:, None, 0]
        dy = xy[None, :, 1] - xy[:, None, 1]
        return dx * dx + dy * dy <= self.params.range * self.params.range

    def delays(self, step: int) -> np.ndarray:
        """(recipient, sender) -> delay in steps of the beacons sent at `step`, or -1 when lost."""
        senders = np.arange(self.agents, dtype=np.uint64)[None, :]
        lost = random_arrays.uniform(self.key, self.streams, step, 2 * senders) < self.params.loss
        late = random_arrays.uniform(self.key, self.streams, step, 2 * senders + 1) * (self.params.delay + 1)
        delay = late.astype(np.int64)
        delay[lost] = -1
        np.fill_diagonal(delay, -1)
        return delay

    def deliver(
        self, step: int, beacons: Mapping[int, Row], recipients: Sequence[int], positions: Sequence[Point]
    ) -> dict[int, list[Row]]:
        """Send `beacons` (sender -> row) of `step` from the senders' true `positions` (every buoy's);
        each recipient's rows arriving at `step`."""
        heard = None if self.params.range is None else self.in_range(positions)
        if self.perfect:
            return {
                i: [row for j, row in beacons.items() if j != i and (heard is None or heard[i, j])] for i in recipients
            }
        delay = self.delays(step)
        if heard is not None:
            delay[~heard] = -1
        for j, row in beacons.items():
            for i in np.flatnonzero(delay[:, j] >= 0):
                self.in_flight[step + int(delay[i, j])][int(i)][j] = row  # a later send overwrites: newest wins
        arriving = self.in_flight.pop(step, {})
        return {i: list(arriving.get(i, {}).values()) for i in recipients}
