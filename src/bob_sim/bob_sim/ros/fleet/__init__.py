"""bob-fleet: the run of a fleet as ROS 2 processes (options, processes, DDS domain and profiles, shared
memory files, network namespaces, agent hosting, the result record)."""
