"""Plain-Python pieces shared by the workspace's packages (no ROS imports)."""
