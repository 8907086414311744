"""The metrics node over ROS 2 topics."""
