"""Formation-shape stabilization of relative sensing networks (J. Cortés, 2009) for ROS 1."""
