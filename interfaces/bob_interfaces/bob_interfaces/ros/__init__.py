"""The ROS side of the contract: QoS, message conversions, node plumbing (rclpy and message packages)."""
