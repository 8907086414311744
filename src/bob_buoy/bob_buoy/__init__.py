"""A buoy's hardware boundary: GPS, sensor and drive bridges and the safety gate between agent and drive."""
