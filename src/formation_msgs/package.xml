<?xml version="1.0"?>
<package format="3">
  <name>formation_msgs</name>
  <version>0.1.0</version>
  <description>
    The formation workspace's message and service types, and nothing else, so that a client
    (a C++ node, another robot's code, a bag reader) depends on them alone: FormationStatus
    (the formation node's latched state), ActiveFormation (what the distributed agents follow),
    ScenarioEvent (one step of a test series), TeamPoses (every robot's pose in one message);
    SetFormation and SetRotation.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
</package>
