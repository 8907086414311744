"""The recorder node: a run as a rosbag2 bag."""
