<?xml version="1.0"?>
<package format="3">
  <name>turtlesim</name>
  <version>0.10.2</version>
  <description>
    turtlesim's message and service types (Pose, Color, Spawn, Kill, SetPen, TeleportAbsolute,
    TeleportRelative), defined exactly as in ROS 1 Noetic's turtlesim so that type names and md5
    sums match and clients and bags written for turtlesim work unchanged. Types only: the
    simulator itself is the headless_turtlesim package.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>std_msgs</build_depend>
  <build_export_depend>std_msgs</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>std_msgs</exec_depend>
</package>
