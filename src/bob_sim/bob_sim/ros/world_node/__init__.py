"""The world node (bob-world): the simulated world over ROS 2 topics, its lockstep barrier, start-up
handshake, record and diagnostics."""
