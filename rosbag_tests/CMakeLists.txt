cmake_minimum_required(VERSION 3.0.2)
project(rosbag_tests)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/plot_bag DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY bags DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/recording.test)
  foreach(series 1 2 3)
    add_rostest(test/replay.test ARGS series:=${series})
    add_rostest(test/outcome.test ARGS series:=${series})
    add_rostest(test/live.test ARGS series:=${series})
  endforeach()
  # distributed:=true (one formation_agent per robot): the formation switch and the rotation
  # (series 2 by hand: rostest rosbag_tests live.test series:=2 distributed:=true)
  foreach(series 1 3)
    add_rostest(test/live.test ARGS series:=${series} distributed:=true)
  endforeach()
endif()
