"""The reference engine with every buoy's hardware boundary in the loop (the chain of `bob-fleet --drivers
sim`, without ROS): each step the world's drivers (bob_sim.world.drivers) give a buoy a GPS fix in
latitude/longitude about the datum, its hull's heading and its contacts in the body frame; the bridges'
cores (bob_buoy) turn them into the agent's pose and detections in `map`; the agent's velocity goes
through the safety gate and the drive bridge to a body-frame (forward, yaw rate), which the simulated
drive turns into the world's displacement.

With exact sensing it equals ReferenceWorld up to the conversion error: float64 degrees resolve a
position to about 1e-15 m at a datum at (0, 0) and 1e-9 m at 60 degrees of latitude, and the swarm's
dynamics amplify such a difference (as they amplify any: tests/test_chain.py).
"""

from bob_buoy.drive import DriveRules, body_command
from bob_buoy.frames import heading_of
from bob_buoy.gate import Gate, GateRules
from bob_buoy.geodesy import Datum
from bob_buoy.gps import GpsRules, read_fix
from bob_buoy.sensing import SensingRules, SensorCore
from bob_interfaces.beacon import BeaconRow
from bob_interfaces.steps import StepClock
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import Scenario
from bob_sim.world.drivers import SimDrivers
from bob_sim.world.step import AgentInputs

UNKNOWN_COVARIANCE = 0  # sensor_msgs/NavSatFix.COVARIANCE_TYPE_UNKNOWN: the simulated GPS reports none
STATUS_FIX = 0


class ChainWorld(ReferenceWorld):
    """One replica with every buoy's GPS, sensor and drive bridges and safety gate between it and the world;
    no limit of the bridges bites (speed and turn limits far beyond the model's, a fence-free gate)."""

    def __init__(self, scenario: Scenario, datum: Datum, replica: int = 0) -> None:
        super().__init__(scenario, replica)
        n, self.datum = scenario.agents, datum
        self.clock = StepClock(1.0)
        self.drivers = SimDrivers(n, datum, metres_per_unit=1.0, seconds_per_step=1.0)
        self.gps = GpsRules(max_distance_m=1e7)
        self.sensors = [SensorCore(SensingRules(max_range_m=1e7)) for _ in range(n)]
        self.gates = [Gate(GateRules()) for _ in range(n)]
        self.drive_rules = DriveRules(max_speed=1e9, max_yaw_rate=1e9, turn_time_s=1.0)

    def perceive(self, i: int, t: int, seen: AgentInputs) -> BeaconRow:
        ns = self.clock.ns(t)
        fix = read_fix(self.datum, self.gps, ns, STATUS_FIX, *self.drivers.fix(seen.pose), [0.0] * 9,
                       UNKNOWN_COVARIANCE)  # fmt: skip
        sensor = self.sensors[i]
        sensor.on_contacts(ns, self.drivers.contacts(i, seen.pose, seen.detections), ns)
        sensor.on_heading(ns, self.heading(i), ns)
        [detections] = sensor.on_position(ns, fix.x, fix.y, ns)
        self.gates[i].on_pose(ns, fix.x, fix.y)
        return self.buoys[i].perceive(t, fix.x, fix.y, detections.points)

    def heading(self, i: int) -> float:
        """Buoy i's heading as its bridges read it: the yaw of its IMU's quaternion."""
        return heading_of(*self.drivers.orientation(i), 0.0)

    def decide(self, i: int, rows: list[BeaconRow]) -> None:
        self.buoys[i].hear(rows)
        state = self.buoys[i].decide()
        ns = self.clock.ns(self.t)
        command, _ = self.gates[i].command(ns, ns, (state.vx, state.vy))
        forward, yaw_rate = body_command(self.drive_rules, command.vx, command.vy, self.heading(i))
        self.world.agent_commands[i] = self.drivers.drive(i, forward, yaw_rate)
