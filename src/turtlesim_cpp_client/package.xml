<?xml version="1.0"?>
<package format="3">
  <name>turtlesim_cpp_client</name>
  <version>0.1.0</version>
  <description>
    Keeps turtlesim's C++ clients working: a roscpp turtlesim client, built by catkin against
    the workspace's generated turtlesim headers, run as a rostest against headless_turtlesim: reset, spawn (and its errors), kill,
    teleport_absolute and teleport_relative, set_pen with color_sensor, one cmd_vel checked
    against turtlesim's kinematics (16 ms steps, 1 s command timeout, holonomic linear.y, the
    wall clamp), and a closed loop that drives by cmd_vel from a ros::Timer while it reads pose,
    as turtlesim's own C++ tutorials do.
    Only the test is built, and only with CATKIN_ENABLE_TESTING.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>roscpp</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>turtlesim</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>headless_turtlesim</test_depend>
  <test_depend>libgtest-dev</test_depend>
</package>
