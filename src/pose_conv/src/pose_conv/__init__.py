"""pose_conv: turtlesim Pose -> robot pose (PoseStamped + tf) converter."""
