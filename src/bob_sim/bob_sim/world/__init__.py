"""World kinematics and sensing: placement, contacts and detections, and the agents' move."""
