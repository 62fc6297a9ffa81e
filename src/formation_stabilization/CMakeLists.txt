cmake_minimum_required(VERSION 3.0.2)
project(formation_stabilization)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

catkin_python_setup()

add_service_files(FILES SetFormation.srv SetRotation.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)

catkin_install_python(PROGRAMS nodes/${PROJECT_NAME}_node nodes/spawn_agents nodes/launch_agents
  nodes/scenario nodes/lossy_relay nodes/safety_filter
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/node.test)
  add_rostest(test/faults.test)
  add_rostest(test/respawn.test)
  add_rostest(test/launch_errors.test)
  # square.launch and line.launch end to end, accelerated, from three seeds each
  foreach(formation square line)
    foreach(seed 1 2 3)
      add_rostest(test/e2e.test ARGS formation:=${formation} seed:=${seed})
    endforeach()
  endforeach()
  # another size: eight turtles on a sparse directed graph, through config:=
  add_rostest(test/e2e.test ARGS formation:=octagon seed:=5 bound:=200 config:=${PROJECT_SOURCE_DIR}/config/eight.yaml)
  # lost and late poses (partial asynchrony): still the formation
  foreach(seed 1 2 3)
    add_rostest(test/e2e.test ARGS formation:=square seed:=${seed} lossy:=true)
  endforeach()
  # a large sparse graph (200 agents on a ring): the node holds it as CSR
  add_rostest(test/sparse_node.test)
  # the safety filter: collision courses keep safety_distance and still reach the formation
  # (head-on pair, eight turtles swapping across a circle; series 1 from a seed, 24, whose
  # turtles come 0.17 m close without the filter, in bench/safety.py's model and live)
  add_rostest(test/safety.test ARGS case:=swap2 seed:=1)
  add_rostest(test/safety.test ARGS case:=swap8 seed:=1)
  add_rostest(test/safety_series1.test ARGS seed:=24)
endif()
