<?xml version="1.0"?>
<package format="3">
  <name>formation_safety</name>
  <version>0.1.0</version>
  <description>
    Collision safety for teams of unicycle robots with safety barrier certificates (Wang, Ames,
    Egerstedt 2017): the maths as plain Python modules (look-ahead points, barrier terms, the
    quadratic program, the deadlock rules, the central filter) and the safety_filter node
    between the robots' controllers and their bases. Needs neither the formation code nor the
    simulator: any multi-robot ROS 1 project with PoseStamped poses and Twist commands can use it.
  </description>
  <maintainer email="formation@example.org">Formation workspace maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>   <!-- emergency_stop: /set_emergency_stop -->
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>formation_msgs</exec_depend>     <!-- TeamPoses -->
  <exec_depend>formation_common</exec_depend>   <!-- parameter checks, the tick, quaternion -> yaw, the agents -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-cvxopt</exec_depend>
  <exec_depend>python3-scipy</exec_depend>      <!-- SLSQP, the QP's second opinion -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- the unit tests step turtlesim's unicycle kinematics (the closed-loop tests of the filter,
       on the testbed's model of the whole system, are formation_testbed's) -->
  <test_depend>headless_turtlesim</test_depend>
</package>
