"""Display-free re-implementation of ROS 1 Noetic turtlesim (ROS-free core plus a rospy node)."""
