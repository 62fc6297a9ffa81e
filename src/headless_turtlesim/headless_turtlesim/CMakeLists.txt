cmake_minimum_required(VERSION 3.0.2)
project(headless_turtlesim)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS nodes/turtlesim_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(t interface sim_time sim_time_public draw_square shutdown pacing undriven pipelined)
    add_rostest(test/${t}.test)
  endforeach()
endif()
