# Top-level CMakeLists.txt of the catkin workspace (the repository root is the workspace root).
# It does what catkin's toplevel.cmake does: find catkin, then let catkin_workspace() find every
# package below this folder (src/*, rosbag_tests/) and build them in dependency order.
cmake_minimum_required(VERSION 3.0.2)
project(formation_workspace)
set(CATKIN_TOPLEVEL TRUE)
set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
find_package(catkin REQUIRED NO_POLICY_SCOPE)
unset(CATKIN_TOPLEVEL_FIND_PACKAGE)
catkin_workspace()
