<?xml version="1.0"?>
<package format="3">
  <name>rosbag_tests</name>
  <version>0.1.0</version>
  <description>
    Recorded bags of the report's three test series (real output of the real nodes), and the
    rostests that replay them into a live formation_stabilization node, check their outcome,
    and run each series live; plus a tool that draws a bag's trajectories as a PNG.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>formation_stabilization</exec_depend>   <!-- the algorithm: what each series must show -->
  <exec_depend>formation_testbed</exec_depend>         <!-- the series' definitions -->
  <exec_depend>formation_msgs</exec_depend>            <!-- the recorded ScenarioEvent -->
  <exec_depend>first_turn_then_move</exec_depend>   <!-- plot_bag: the controller's speed limit -->
  <exec_depend>headless_turtlesim</exec_depend>     <!-- plot_bag: the world, its step, the default pose -->
  <exec_depend>rosbag</exec_depend>
  <exec_depend>genpy</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>formation_bringup</test_depend>   <!-- the live and recording tests run the series' launch files -->
  <test_depend>formation_common</test_depend>    <!-- waiting on the status and the scenario's summary -->
  <test_depend>rosgraph</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
