"""BoB world kinematics and sensing, the batch simulator, scenarios and experiments."""
