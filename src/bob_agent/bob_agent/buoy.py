"""One buoy's strategy over time, from plain values: it perceives, hears beacons, and decides.

This is the agent of docs/model.md sections 2-3 with its memory across steps, without messages, clocks
or validation (bob_agent.core adds those for the node). The reference engine runs one Buoy per
agent, so the node and the engine share every rule: which beacons are held and for how long, which
sightings they still carry, and the decision itself.
"""

from collections.abc import Iterable, Sequence
from dataclasses import replace

from bob_agent import strategy
from bob_agent.params import AgentParams
from bob_interfaces.beacon import BeaconRow
from bob_interfaces.randomness import StreamKind, stream_id, uniform


class Buoy:
    """Buoy `buoy_id`'s state, the newest beacon heard from each sender, and its random stream."""

    def __init__(self, buoy_id: int, params: AgentParams, key: int, max_age: int, k_max: int = 1_000_000) -> None:
        """`k_max` bounds an adaptive k (N - 1 in a fleet of N)."""
        self.buoy_id, self.params, self.key, self.max_age, self.k_max = buoy_id, params, key, max_age, k_max
        self.stream = stream_id(StreamKind.AGENT, buoy_id)
        self.state: strategy.AgentState | None = None
        self.perceived: int | None = None  # the step of the last perception
        self.perceived_state: strategy.AgentState | None = None  # the state right after it
        self.heard: dict[int, BeaconRow] = {}  # sender -> newest beacon
        self.recorded = False  # the mode recorded at the start of the perceived step

    def perceive(self, step: int, x: float, y: float, detections: Sequence[tuple[float, float]]) -> BeaconRow:
        """Phase B at (x, y): record the mode, adopt the nearest detection, expire memory; the beacon to send."""
        state = strategy.initial_state(x, y, self.params) if self.state is None else replace(self.state, x=x, y=y)
        self.recorded = state.tracking
        self.state = self.perceived_state = strategy.perceive(state, detections, step, self.params)
        self.perceived = step
        return BeaconRow(self.buoy_id, step, x, y, self.state.sighting, self.recorded)

    def hear(self, rows: Iterable[BeaconRow]) -> None:
        """Keep the newest beacon of each sender."""
        for row in rows:
            if row.sender not in self.heard or row.step > self.heard[row.sender].step:
                self.heard[row.sender] = row

    def usable_beacons(self, step: int) -> list[BeaconRow]:
        """The held beacons at most `max_age` steps old at `step` (older ones are forgotten); a sighting
        older than t_mem is left out, as its sender would have forgotten it."""
        t_mem = self.params.t_mem
        self.heard = {s: r for s, r in self.heard.items() if step - r.step <= self.max_age}
        return [
            r if r.sighting is None or step - r.sighting.time <= t_mem else replace(r, sighting=None)
            for r in self.heard.values()
            if r.step <= step
        ]

    def decide(self) -> strategy.AgentState | None:
        """Phases C and D's velocity for the perceived step, from the beacons held now (None before any
        perception). Deciding again in the same step starts again from the perceived state."""
        if self.perceived_state is None:
            return None
        step, perceived, params = self.perceived, self.perceived_state, self.params
        k = strategy.current_k(perceived, params)
        heard = self.usable_beacons(step)
        repelling = params.repulsion_k(k)
        nearest = strategy.nearest_neighbours(perceived, heard, max(k, repelling))
        if params.network == "symmetric":
            informers = strategy.symmetric_neighbours(perceived, self.buoy_id, heard, k, params)
        else:
            informers = nearest[:k]
        draw = lambda: uniform(self.key, self.stream, step, 0)  # noqa: E731 - called only with an attraction
        state = strategy.decide(perceived, informers, params, draw, k, nearest[:repelling])
        if params.adapt != "none":
            state = strategy.adapt_k(state, perceived.sighting, step, heard, self.recorded, params, self.k_max)
        self.state = state
        return state

    def halt(self) -> None:
        """Keep still: a zero velocity (after a command that could not be used)."""
        self.state = replace(self.state, vx=0.0, vy=0.0)
