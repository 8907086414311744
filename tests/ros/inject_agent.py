"""Publish bad inputs to buoy 1's agent in a running 3-buoy fleet (domain and transport from the environment):
beacon rows from outside the fleet, from the future, non-finite or with its own id, a pose in another
frame and detections outside the arena."""

import math
import time

import rclpy
from geometry_msgs.msg import PoseArray, PoseStamped
from std_msgs.msg import Float64MultiArray

from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.ros import messages, qos
from bob_interfaces.steps import StepClock

COPIES = 3


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("agent_injector")
    profile = qos.STEP_QOS
    inbox = node.create_publisher(Float64MultiArray, "/bob_1/inbox", profile)
    pose = node.create_publisher(PoseStamped, "/bob_1/pose", profile)
    detections = node.create_publisher(PoseArray, "/bob_1/detections", profile)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p in (inbox, pose, detections)):
        rclpy.spin_once(node, timeout_sec=0.1)
    stamp = messages.step_stamp(StepClock(1.0), 3)
    rows = [
        BeaconRow(9, 1, 0.0, 0.0, None, False),  # not in the fleet
        BeaconRow(2, 10**9, 0.0, 0.0, None, False),  # from the future
        BeaconRow(1, 1, 0.0, 0.0, None, False),  # its own id
    ]
    values = [beacon_values(r) for r in rows] + [[0.0, 1.0, math.nan, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
    wrong_frame = messages.pose_stamped(0.0, 0.0, stamp)
    wrong_frame.header.frame_id = "odom"
    for _ in range(COPIES):
        inbox.publish(messages.beacon_rows_message(values))
        pose.publish(wrong_frame)
        detections.publish(messages.pose_array([(1000.0, 0.0)], stamp))
        rclpy.spin_once(node, timeout_sec=0.1)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
