"""The buoys' hardware as the simulated world plays it (`bob-fleet --drivers sim`): what a GPS, an IMU, a
contact sensor and a differential-thrust drive would give and take, so every buoy runs its real chain
(GPS and sensor bridges -> agent -> gate -> drive bridge, bob_buoy).

- GPS: the buoy's perceived position (the sensing model's pose, with its noise) in metres, as latitude
  and longitude about the scenario's datum (bob_buoy.geodesy);
- IMU: the hull's heading, yaw counter-clockwise from east;
- contacts: the detections (the sensing model's, with its noise), in the body frame (x forward, y left);
- drive: a body-frame (forward speed, yaw rate) held for one step: the hull turns by yaw rate x step, then
  runs at the forward speed along its new heading; the displacement is the world's velocity command.

Distances in the world are model units; `metres_per_unit` converts (1.0 in simulation).
"""

import math
from collections.abc import Sequence

from bob_buoy.frames import map_to_body
from bob_buoy.geodesy import Datum
from bob_interfaces.geometry import Point


class SimDrivers:
    """Every buoy's GPS, IMU, contact sensor and drive; the hulls' headings are the drivers' state."""

    def __init__(self, agents: int, datum: Datum, metres_per_unit: float, seconds_per_step: float) -> None:
        self.datum, self.metres, self.seconds = datum, metres_per_unit, seconds_per_step
        self.headings = [0.0] * agents

    def fix(self, position: Point) -> tuple[float, float]:
        """(lat, lon) of a perceived position."""
        return self.datum.to_geodetic(position[0] * self.metres, position[1] * self.metres)

    def orientation(self, i: int) -> tuple[float, float, float, float]:
        """Buoy i's hull orientation as its IMU reports it: a quaternion (x, y, z, w), a yaw about z."""
        yaw = self.headings[i]
        return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)

    def contacts(self, i: int, position: Point, detections: Sequence[Point]) -> list[Point]:
        """The detections, in metres in buoy i's body frame at `position`."""
        m, yaw = self.metres, self.headings[i]
        return [map_to_body(position[0] * m, position[1] * m, yaw, p[0] * m, p[1] * m) for p in detections]

    def drive(self, i: int, forward: float, yaw_rate: float) -> Point:
        """Turn buoy i's hull and run it for one step; its displacement in model units."""
        heading = self.headings[i] + yaw_rate * self.seconds
        self.headings[i] = math.atan2(math.sin(heading), math.cos(heading))
        run = forward * self.seconds / self.metres
        return run * math.cos(heading), run * math.sin(heading)
