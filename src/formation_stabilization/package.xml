<?xml version="1.0"?>
<package format="3">
  <name>formation_stabilization</name>
  <version>0.1.0</version>
  <description>
    Formation-shape stabilization of a team of ground robots with J. Cortes' globally convergent
    update rule (Automatica 45(12), 2009), as ported from S. Liu's 2016 ROS report: the
    algorithm as a ROS-free Python module, the formation_stabilization node that turns every
    robot's pose into its goal, and the launch files that run the whole system.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>formation_common</exec_depend>   <!-- the parameter checks -->
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>pose_conv</exec_depend>
  <exec_depend>first_turn_then_move</exec_depend>
  <exec_depend>headless_turtlesim</exec_depend>
  <exec_depend>turtlesim</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-cvxopt</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
