"""The BoB contract: topic names, parameter facts, beacon rows, random streams and geometry (plain);
its ROS side (QoS, message conversions, node plumbing) in bob_interfaces.ros."""
