"""Publish malformed messages into a running fleet (ROS_DOMAIN_ID and transport from the environment)."""

import math
import time

import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

from bob_interfaces.ros import messages
from bob_interfaces.steps import StepClock


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("injector")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    beacon = node.create_publisher(Float64MultiArray, "/bob_0/beacon", qos)
    cmd = node.create_publisher(TwistStamped, "/bob_1/cmd_vel", qos)
    pose = node.create_publisher(PoseStamped, "/bob_2/pose", qos)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not (beacon.get_subscription_count() and cmd.get_subscription_count()):
        rclpy.spin_once(node, timeout_sec=0.1)
    good = [0.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for _ in range(3):
        beacon.publish(Float64MultiArray(data=[1.0, 2.0, 3.0]))  # bad shape
        beacon.publish(Float64MultiArray(data=[0.0, 5.0, math.nan, *good[3:]]))  # non-finite
        beacon.publish(Float64MultiArray(data=[3.0, *good[1:]]))  # another buoy's id on bob_0's topic
        cmd.publish(messages.twist_stamped(math.inf, 0.0, messages.step_stamp(StepClock(1.0), 7)))
        pose.publish(messages.pose_stamped(math.nan, 1.0, messages.step_stamp(StepClock(1.0), 7)))
        rclpy.spin_once(node, timeout_sec=0.1)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
