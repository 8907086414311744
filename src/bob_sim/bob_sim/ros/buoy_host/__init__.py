"""Whole buoys in simulation (`bob-fleet --drivers sim`): each buoy's agent, bridges and gate with the world's
drivers for its GPS, IMU, contact sensor and drive."""
