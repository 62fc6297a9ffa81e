cmake_minimum_required(VERSION 3.0.2)
project(formation_safety)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()

catkin_install_python(PROGRAMS nodes/safety_filter nodes/robot_safety_filter nodes/team_poses nodes/emergency_stop
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The unit tests (test/unit, pytest) run from the workspace's `make unit`; the filter's rostests
# run it inside the whole system and live in formation_bringup.
