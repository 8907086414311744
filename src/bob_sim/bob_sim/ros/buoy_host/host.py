"""Whole simulated buoys in one process (`bob-fleet --drivers sim`): for each, its agent, GPS, sensor and
drive bridges and safety gate (bob_buoy), wired as on the water, and the world's drivers of its hardware
(bob_sim.ros.buoy_host.drivers). Topics in /bob_<i> (or /NS/bob_<i>):

    world --pose, detections--> sim_drivers --fix, imu, contacts--> gps_bridge, sensor_bridge
    gps_bridge --gps/pose--> agent, sensor_bridge, gate;  sensor_bridge --sensor/detections--> agent
    agent --agent/cmd_vel--> gate --cmd_vel_gated--> drive_bridge --drive_cmd--> sim_drivers --cmd_vel--> world

The agent's beacon and inbox are the world's, as in any fleet. Every input of the chain is RELIABLE (as the
world publishes), so a lockstep step never loses one; the bridges' limits are set far beyond the model's
speeds, and the gate has no geofence unless given one, so the chain changes nothing but the frames.

    python -m bob_sim.ros.buoy_host.host --ids 0,1 [--namespace /NS] [--datum LAT,LON] --ros-args --params-file ...
"""

import argparse
import sys

from rclpy.parameter import Parameter
from rclpy.utilities import remove_ros_args

from bob_agent.ros.node import AgentNode
from bob_buoy.geodesy import Datum
from bob_buoy.ros.drive_bridge import DriveBridgeNode
from bob_buoy.ros.gate_node import GateNode
from bob_buoy.ros.gps_bridge import GpsBridgeNode
from bob_buoy.ros.sensor_bridge import SensorBridgeNode
from bob_interfaces import topics
from bob_interfaces.ros import spinning
from bob_interfaces.validation import ParameterError
from bob_sim.ros.buoy_host.drivers import SimDriverNode

GPS_POSE, SENSOR_DETECTIONS, AGENT_CMD_VEL = "gps/pose", "sensor/detections", "agent/cmd_vel"
UNBOUNDED = 1e9  # the bridges' limits in simulation: far beyond any model speed, turn or range


def remaps(pairs: dict[str, str]) -> list[str]:
    return ["--ros-args", *[arg for source, target in pairs.items() for arg in ("-r", f"{source}:={target}")]]


def reliable(namespace: str, *inputs: str) -> list[Parameter]:
    """QoS overrides that make a node's subscriptions to `inputs` (relative to `namespace`) RELIABLE."""
    return [Parameter(f"qos_overrides.{namespace}/{name}.subscription.reliability", value="reliable")
            for name in inputs]  # fmt: skip


def values(**named: object) -> list[Parameter]:
    return [Parameter(name, value=value) for name, value in named.items()]


def buoy_nodes(
    index: int, fleet: str, datum: Datum, seconds_per_step: float, gate_rate: float, fence: list[float] | None = None
) -> list:
    """Buoy `index`'s agent, bridges, gate (with the geofence `fence`, [lat0, lon0, ...], if given) and
    simulated drivers."""
    ns = topics.buoy_namespace(index, fleet)
    common = values(use_sim_time=True)
    where = values(datum_lat=datum.datum_lat, datum_lon=datum.datum_lon)
    gps = [*common, *where, *values(max_distance_m=UNBOUNDED), *reliable(ns, "fix")]
    sensor = [*common, *values(max_range_m=UNBOUNDED), *reliable(ns, GPS_POSE, "imu", "contacts")]
    gate = [*common, *where, *values(rate=gate_rate, pose_timeout_s=3.0 * seconds_per_step), *reliable(ns, GPS_POSE)]
    if fence:
        gate += values(geofence=fence, geofence_margin_m=0.5, return_speed=0.1)  # a model buoy's speed
    drive = values(stamped=True, max_speed=UNBOUNDED, max_yaw_rate=UNBOUNDED, turn_time_s=seconds_per_step,
                   max_heading_age_s=UNBOUNDED)  # fmt: skip
    agent_remaps = {topics.POSE: GPS_POSE, topics.DETECTIONS: SENSOR_DETECTIONS, topics.CMD_VEL: AGENT_CMD_VEL}
    return [
        AgentNode(ns, cli_args=remaps(agent_remaps), parameter_overrides=reliable(ns, GPS_POSE, SENSOR_DETECTIONS)),
        GpsBridgeNode(ns, cli_args=remaps({topics.POSE: GPS_POSE}), parameter_overrides=gps),
        SensorBridgeNode(ns, cli_args=remaps({topics.POSE: GPS_POSE, topics.DETECTIONS: SENSOR_DETECTIONS}),
                         parameter_overrides=sensor),
        GateNode(ns, cli_args=remaps({topics.POSE: GPS_POSE, topics.CMD_VEL: AGENT_CMD_VEL}), parameter_overrides=gate),
        DriveBridgeNode(ns, parameter_overrides=[*common, *drive, *reliable(ns, "imu")]),
        SimDriverNode(index, ns, datum, seconds_per_step, parameter_overrides=common),
    ]


def main(args: list[str] | None = None) -> int:
    argv = sys.argv if args is None else args
    parser = argparse.ArgumentParser(prog="bob-buoy-host")
    parser.add_argument("--ids", required=True, help="comma-separated buoy indices, e.g. 0,1,2")
    parser.add_argument("--namespace", default="", help="the fleet namespace /NS (default: none)")
    parser.add_argument("--datum", default="0.0,0.0", help="LAT,LON of the map frame's origin, degrees")
    parser.add_argument("--seconds-per-step", type=float, default=1.0, help="seconds of sim time per step")
    parser.add_argument("--gate-rate", type=float, default=0.0, help="the gates' own command rate, Hz (0: lockstep)")
    parser.add_argument("--geofence", default="", help="--geofence=LAT0,LON0,...: each gate's geofence (default none)")
    options = parser.parse_args(remove_ros_args(argv)[1:])
    fleet = topics.fleet_namespace(options.namespace)
    ids = [int(i) for i in options.ids.split(",")]
    try:
        datum = Datum(*(float(v) for v in options.datum.split(",")))
    except (ValueError, TypeError, ParameterError) as error:
        print(f"bob-buoy-host: --datum {options.datum}: LAT,LON in degrees ({error})", file=sys.stderr)
        return 2
    step, rate = options.seconds_per_step, options.gate_rate
    fence = [float(v) for v in options.geofence.split(",")] if options.geofence else None
    make = lambda: [node for i in ids for node in buoy_nodes(i, fleet, datum, step, rate, fence)]  # noqa: E731
    return spinning.run("bob-buoy-host", make, argv)


if __name__ == "__main__":
    sys.exit(main())
