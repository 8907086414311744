"""The target node over ROS 2 topics."""
