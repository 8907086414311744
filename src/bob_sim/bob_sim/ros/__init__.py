"""The ROS side of the simulator: the world node (with the link layer), agent hosting, the fleet orchestrator."""
