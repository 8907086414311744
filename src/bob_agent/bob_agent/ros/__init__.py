"""The agent node over ROS 2 topics (managed or not), and its /diagnostics."""
