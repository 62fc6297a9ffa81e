<?xml version="1.0"?>
<package format="3">
  <name>formation_common</name>
  <version>0.1.0</version>
  <description>
    Utilities every package of the formation workspace may depend on without pulling a
    controller, the formation law or the simulator: the checks of parameter values (params: a
    finite number within bounds, an integer, a bool, a frame name, a workspace rectangle, a ROS
    base name, a list of agent names, each giving the reason a value is refused in one style;
    plain Python), the drivers' tick in ROS time (tick), quaternion -> yaw (geometry), and
    waiting on the formation node's latched status (status).
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>            <!-- tick, status -->
  <exec_depend>formation_msgs</exec_depend>   <!-- status: FormationStatus, ScenarioEvent -->
  <exec_depend>rosgraph</exec_depend>         <!-- processes: waiting for a launch's master -->
  <exec_depend>std_msgs</exec_depend>         <!-- estop: the latched /emergency_stop -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-numpy</test_depend>   <!-- numpy numbers are numbers too -->
</package>
