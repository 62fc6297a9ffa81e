cmake_minimum_required(VERSION 3.0.2)
project(formation_stabilization)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()

catkin_install_python(PROGRAMS nodes/${PROJECT_NAME}_node nodes/formation_agent nodes/formation_coordinator
  nodes/agent_params nodes/formation_markers
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# square.launch and line.launch: the design's entry point (they bring up formation_bringup's system)
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# The nodes of this package on their own (the whole system's rostests are formation_bringup's).
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/node.test)
  add_rostest(test/faults.test)
  add_rostest(test/faults.test ARGS batch:=true)   # the robot poses in one /robot_poses (~robot_poses)
  add_rostest(test/fast_clock.test)
  add_rostest(test/agent.test)
  # a large sparse graph (200 agents on a ring): the node holds it as CSR
  add_rostest(test/sparse_node.test)
  # rviz's markers against the formation node's state: the report's graph with safety circles,
  # and eight.yaml's digraph (arrows) without
  add_rostest(test/markers.test)
  add_rostest(test/markers.test ARGS safety_distance:=0 case:=eight)
endif()
