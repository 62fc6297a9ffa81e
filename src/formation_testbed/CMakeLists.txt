cmake_minimum_required(VERSION 3.0.2)
project(formation_testbed)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()

catkin_install_python(PROGRAMS nodes/spawn_agents nodes/scenario nodes/lossy_relay
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The unit tests (test/unit, pytest) run from the workspace's `make unit`; the nodes' rostests
# run them inside the whole system and live in formation_bringup.
