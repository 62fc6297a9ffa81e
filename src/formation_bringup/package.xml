<?xml version="1.0"?>
<package format="3">
  <name>formation_bringup</name>
  <version>0.1.0</version>
  <description>
    Brings the formation system up: the launch files (the whole system, the series, one agent's
    robot-side nodes, one robot on its own machine, the robots across machines), the formation
    configs (team, graph, formations, arena), the rviz config, launch_agents (one agent.launch
    per configured agent: roslaunch XML cannot loop), robot_nodes (every agent's robot side in
    one process) and the whole system's rostests.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>roslib</exec_depend>   <!-- launch_agents: is turtlesim_node installed (sim:=turtlesim) -->
  <exec_depend>python3-yaml</exec_depend>
  <!-- machines.launch: roslaunch's ssh (only recommended by roslaunch's Debian package) -->
  <exec_depend>python3-paramiko</exec_depend>
  <exec_depend>openssh-client</exec_depend>
  <exec_depend>formation_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>formation_common</exec_depend>
  <exec_depend>formation_stabilization</exec_depend>
  <exec_depend>formation_safety</exec_depend>
  <exec_depend>topic_tools</exec_depend>
  <exec_depend>pose_conv</exec_depend>
  <exec_depend>first_turn_then_move</exec_depend>
  <!-- the simulated system (sim:=headless, the default): the simulator and its testbed -->
  <exec_depend>headless_turtlesim</exec_depend>
  <exec_depend>turtlesim</exec_depend>
  <exec_depend>formation_testbed</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- make test-hosts: network namespaces, veths without offloads, an sshd per host -->
  <test_depend>iproute2</test_depend>
  <test_depend>ethtool</test_depend>
  <test_depend>openssh-server</test_depend>
</package>
