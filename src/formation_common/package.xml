<?xml version="1.0"?>
<package format="3">
  <name>formation_common</name>
  <version>0.1.0</version>
  <description>
    ROS-free checks of parameter values shared by the workspace's nodes (a finite number within
    bounds, an integer, a bool, a frame name, a workspace rectangle, a ROS base name, a list of
    agent names), each giving the reason a value is refused in one style. Plain Python.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-numpy</test_depend>   <!-- numpy numbers are numbers too -->
</package>
