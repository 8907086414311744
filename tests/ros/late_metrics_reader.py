"""Feeds a metrics node STEPS steps of snapshots, then, only after its last value, starts a node named
`late_reader` that subscribes to /metrics/xi and /metrics/theta; prints the values it got as JSON, with
the Xi values that the feeder's own reader, there from the start, got.

A metrics node with value_reader:=late_reader holds its values until that node is matched, so the late
reader gets every step's; without it they were sent before the reader existed and are lost to it."""

import json
import sys
import time

import rclpy
from geometry_msgs.msg import PoseArray
from rclpy.node import Node
from std_msgs.msg import Float64, UInt32MultiArray

from bob_interfaces import topics
from bob_interfaces.ros import messages, qos
from bob_interfaces.steps import StepClock

STEPS = 3
AGENTS = [(0.0, 0.0), (5.0, 5.0)]  # buoy 0 covers the target at step 2 only
TARGETS = {1: (3.0, 3.0), 2: (0.5, 0.0), 3: (3.0, 3.0)}


def wait_until(node: Node, done, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while not done() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    return done()


def main() -> int:
    rclpy.init()
    feeder = Node("snapshot_feeder")
    profile = qos.SNAPSHOT_QOS
    agents = feeder.create_publisher(PoseArray, topics.SWARM_AGENTS, profile)
    targets = feeder.create_publisher(PoseArray, topics.SWARM_TARGETS, profile)
    modes = feeder.create_publisher(UInt32MultiArray, topics.SWARM_MODES, profile)
    early: list[float] = []  # what a reader there from the start gets
    xi_seen = feeder.create_subscription(Float64, topics.METRICS_XI, lambda m: early.append(m.data), profile)
    matched = (agents, targets, modes)
    if not wait_until(feeder, lambda: all(p.get_subscription_count() for p in matched), 30.0):
        print(json.dumps({"error": "the metrics node never subscribed"}))
        return 1
    # the metrics node's publishers are up (it subscribed first) once the feeder sees one
    wait_until(feeder, lambda: xi_seen.get_publisher_count() > 0, 30.0)
    clock = StepClock(1.0)
    for step in range(1, STEPS + 1):
        agents.publish(messages.pose_array(AGENTS, messages.step_stamp(clock, step)))
        targets.publish(messages.pose_array([TARGETS[step]], messages.step_stamp(clock, step)))
        modes.publish(messages.modes_message(step, [topics.TRACK if step == 2 else 0, 0]))
    wait_until(feeder, lambda: False, 1.0)  # the metrics node computes every step meanwhile
    reader = Node("late_reader")
    got: dict[str, list[float]] = {"xi": [], "theta": []}
    reader.create_subscription(Float64, topics.METRICS_XI, lambda m: got["xi"].append(m.data), profile)
    reader.create_subscription(Float64, topics.METRICS_THETA, lambda m: got["theta"].append(m.data), profile)
    deadline = time.monotonic() + 10.0
    while len(got["theta"]) < STEPS and time.monotonic() < deadline:
        rclpy.spin_once(reader, timeout_sec=0.05)
        rclpy.spin_once(feeder, timeout_sec=0.0)
    wait_until(reader, lambda: False, 0.5)  # anything more than STEPS would show too
    print(json.dumps({**got, "early_xi": early}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
