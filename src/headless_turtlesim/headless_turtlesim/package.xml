<?xml version="1.0"?>
<package format="3">
  <name>headless_turtlesim</name>
  <version>0.1.0</version>
  <description>
    A display-free rospy drop-in for ROS 1 Noetic turtlesim_node (same node name, topics,
    services, parameters, kinematics and error cases), plus simulated time that runs faster
    than real time, configured start-up turtles and PNG snapshots of the canvas.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>turtlesim</exec_depend>
  <exec_depend>formation_msgs</exec_depend>   <!-- TeamPoses (~team_poses_rate), TeamCommands (~team_cmd_vel) -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>formation_common</test_depend>   <!-- processes: test_shutdown stops its launch on every way out -->
  <test_depend>rosgraph</test_depend>
  <test_depend>rosservice</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>python3-pil</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
