<?xml version="1.0"?>
<package format="3">
  <name>pose_conv</name>
  <version>0.1.0</version>
  <description>
    Converts a turtle's turtlesim/Pose into the geometry_msgs/PoseStamped (frame world, ROS-time
    stamp) that an external localization system such as motion capture gives a TurtleBot, and
    broadcasts the matching world -> turtle/base_link tf transform.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>formation_common</exec_depend>   <!-- the parameter checks; its quaternion_yaw tests the inverse of yaw_to_quaternion -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>turtlesim</exec_depend>
  <exec_depend>tf2_ros</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>tf2_msgs</test_depend>
</package>
