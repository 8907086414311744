"""The simulated radio link: which beacons each buoy hears, with seeded loss and delay.

Each step, the beacon of sender j reaches recipient i with probability 1 - loss, after a delay of
0..max_delay steps drawn uniformly; both draws come from recipient i's LINK stream at the sending
step (draws 2j and 2j + 1), so a run's link is reproducible from its seed. A recipient's inbox holds
the newest row of each sender that arrived this step. With loss 0 and delay 0 every live buoy hears
every other one at once, which is the model of MODEL.md.
"""

from array import array
from collections import defaultdict

import numpy as np
from numba import njit

from bob_interfaces.randomness import StreamKind
from bob_interfaces.validation import ParameterError
from bob_sim.engine import jit_random

_LINK = np.uint64(int(StreamKind.LINK))


@njit(cache=True)
def _draws(key: np.uint64, step: int, agents: int, loss: float, max_delay: int) -> np.ndarray:
    """(recipient, sender) -> delay in steps, or -1 when the beacon is lost (the diagonal is -1)."""
    delay = np.full((agents, agents), -1, np.int64)
    for i in range(agents):
        stream = jit_random.stream_id(_LINK, i)
        for j in range(agents):
            if i == j or jit_random.uniform(key, stream, step, 2 * j) < loss:
                continue
            delay[i, j] = int(jit_random.uniform(key, stream, step, 2 * j + 1) * (max_delay + 1))
    return delay


class LinkLayer:
    """Carries each step's beacons to the buoys, perfectly or with seeded loss and delay."""

    def __init__(self, agents: int, key: int, loss: float = 0.0, max_delay: int = 0) -> None:
        if not 0.0 <= loss < 1.0:
            raise ParameterError("link_loss", loss, "a probability in [0, 1)")
        if max_delay < 0:
            raise ParameterError("link_delay", max_delay, "an integer number of steps >= 0")
        self.agents, self.key, self.loss, self.max_delay = agents, np.uint64(key), loss, max_delay
        self.perfect = loss == 0.0 and max_delay == 0
        self.in_flight: dict[int, dict[int, dict[int, array]]] = defaultdict(lambda: defaultdict(dict))

    def deliver(self, step: int, beacons: dict[int, array], recipients: list[int]) -> dict[int, list[array]]:
        """Send `beacons` (sender -> row) of `step`; each recipient's rows arriving at `step`."""
        if self.perfect:
            return {i: [row for j, row in beacons.items() if j != i] for i in recipients}
        delay = _draws(self.key, step, self.agents, self.loss, self.max_delay)
        for j, row in beacons.items():
            for i in np.flatnonzero(delay[:, j] >= 0):
                self.in_flight[step + int(delay[i, j])][int(i)][j] = row  # a later send overwrites: newest wins
        arriving = self.in_flight.pop(step, {})
        return {i: list(arriving.get(i, {}).values()) for i in recipients}
