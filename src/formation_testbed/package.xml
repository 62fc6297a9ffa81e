<?xml version="1.0"?>
<package format="3">
  <name>formation_testbed</name>
  <version>0.1.0</version>
  <description>
    The simulation testbed of the formation workspace, for simulation, tests and benchmarks
    only (nothing a robot runs depends on it): spawn_agents (puts the team into the simulator),
    scenario (the report's three test series, step by step), lossy_relay (lost and late poses),
    and plain-Python models: seeded spawn placement, the series' geometry, the lossy link, and a
    ROS-free model of the whole closed loop on turtlesim's kinematics; helpers that run
    roslaunch on a private master for scripts and tests.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>turtlesim</exec_depend>             <!-- the simulator's types: spawn, kill, teleport -->
  <exec_depend>headless_turtlesim</exec_depend>    <!-- its kinematics and world size -->
  <exec_depend>formation_msgs</exec_depend>
  <exec_depend>formation_common</exec_depend>
  <exec_depend>formation_stabilization</exec_depend>   <!-- the algorithm, for the closed-loop model -->
  <exec_depend>first_turn_then_move</exec_depend>      <!-- the control law (series 2 drive, the model) -->
  <exec_depend>formation_safety</exec_depend>          <!-- the filter in the closed-loop model -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
