<?xml version="1.0"?>
<package format="3">
  <name>first_turn_then_move</name>
  <version>0.1.0</version>
  <description>
    Goal-seeking controller for one unicycle robot (a turtle or a TurtleBot): turns in place
    towards its goal, then drives to it, with hysteresis, velocity caps and a stale-data stop.
    Port of the 2016 report's first_turn_then_move node; the control law is plain Python.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>formation_common</exec_depend>   <!-- the parameter checks, the tick, quaternion -> yaw -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>headless_turtlesim</test_depend>   <!-- the rostest drives the simulator; test/unit/simulate.py steps its kinematics -->
  <test_depend>rosunit</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
