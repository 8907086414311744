"""The ROS programs of the simulation, one folder each: the world node, the fleet orchestrator (bob-fleet),
the recorder and the viewers."""
