"""The buoy's bridge and gate nodes (rclpy), thin adapters over the plain cores of bob_buoy."""
