<?xml version="1.0"?>
<package format="3">
  <name>formation_stabilization</name>
  <version>0.1.0</version>
  <description>
    Formation-shape stabilization of a team of ground robots with J. Cortes' globally convergent
    update rule (Automatica 45(12), 2009), as ported from S. Liu's 2016 ROS report: the
    algorithm as a ROS-free Python module, the formation_stabilization node that turns every
    robot's pose into its goal, its distributed form (formation_agent per robot, the
    formation_coordinator), the rviz markers of the formation, and the report's entry points
    square.launch and line.launch (which bring up formation_bringup's system).
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>formation_msgs</exec_depend>
  <exec_depend>formation_common</exec_depend>   <!-- parameter checks, the tick, quaternion -> yaw -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- square.launch and line.launch only: they include formation_bringup's formation.launch.
       The one edge that points up the package graph (formation_bringup runs this package's
       nodes); ARCHITECTURE.md, "Packages". -->
  <exec_depend>formation_bringup</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>headless_turtlesim</test_depend>   <!-- turtlesim's world, as the configs' arena -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
