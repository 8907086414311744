"""Who is within the sensing radius of whom, and what an agent's sensors make of it (docs/model.md 9.2).

Contacts and coverage use true positions. An agent perceives its own position with Gaussian noise
of `pose_sigma` per axis (draws 0 and 1 of its AGENT_NOISE stream at the step), detects each target
within rho of its true position with probability `p_detect` (draw 2 + 3m for target m), and
perceives a detected target's position with noise `detect_sigma` (draws 3 + 3m and 4 + 3m). With the
defaults nothing is drawn and every perception is the truth.
"""

from collections.abc import Sequence

from bob_interfaces.geometry import Point, within
from bob_interfaces.randomness import StreamKind, normal_pair, stream_id, uniform
from bob_sim.scenario.sea import SensingParams


def contacts(target: Point, agents: Sequence[Point], radius: float) -> list[int]:
    """Indices of the agents within `radius` of the target, in index order."""
    return [i for i, agent in enumerate(agents) if within(target, agent, radius)]


def detections(agent: Point, targets: Sequence[Point], radius: float) -> list[Point]:
    """Positions of the targets within `radius` of the agent, in target index order."""
    return [target for target in targets if within(agent, target, radius)]


class Sensors:
    """What agent i perceives at step t: its pose and its detections, as the sensing options say."""

    def __init__(self, params: SensingParams, key: int, radius: float) -> None:
        self.params, self.key, self.radius = params, key, radius

    def _noisy(self, point: Point, sigma: float, stream: int, t: int, draw: int) -> Point:
        if sigma == 0.0:
            return point
        nx, ny = normal_pair(uniform(self.key, stream, t, draw), uniform(self.key, stream, t, draw + 1))
        return point[0] + sigma * nx, point[1] + sigma * ny

    def pose(self, i: int, t: int, position: Point) -> Point:
        return self._noisy(position, self.params.pose_sigma, stream_id(StreamKind.AGENT_NOISE, i), t, 0)

    def detections(self, i: int, t: int, position: Point, targets: Sequence[Point]) -> list[Point]:
        """The targets within rho of the agent's true position that it detects, as it perceives them."""
        p = self.params
        stream = stream_id(StreamKind.AGENT_NOISE, i)
        seen = []
        for m, target in enumerate(targets):
            if not within(position, target, self.radius):
                continue
            if p.p_detect < 1.0 and uniform(self.key, stream, t, 2 + 3 * m) >= p.p_detect:
                continue
            seen.append(self._noisy(target, p.detect_sigma, stream, t, 3 + 3 * m))
        return seen
