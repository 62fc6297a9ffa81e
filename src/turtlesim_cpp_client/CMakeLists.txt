cmake_minimum_required(VERSION 3.0.2)
project(turtlesim_cpp_client)

# Only the rostest is built, and only with CATKIN_ENABLE_TESTING: a normal build needs neither
# roscpp's headers nor gtest.
find_package(catkin REQUIRED)
if(CATKIN_ENABLE_TESTING)
  find_package(catkin REQUIRED COMPONENTS geometry_msgs roscpp rostest std_srvs turtlesim)
endif()

catkin_package()

if(CATKIN_ENABLE_TESTING)
  include_directories(${catkin_INCLUDE_DIRS})
  # turtlesim's kinematics, services and errors from a roscpp client; once on the simulator's
  # simulated time (the default) and once on wall time, as turtlesim runs
  add_rostest_gtest(turtlesim_client_test test/turtlesim_client.test test/turtlesim_client_test.cpp)
  add_rostest(test/turtlesim_client.test ARGS sim_time:=false DEPENDENCIES turtlesim_client_test)
  target_link_libraries(turtlesim_client_test ${catkin_LIBRARIES})
  # the generated turtlesim headers (turtlesim/Pose.h, turtlesim/Spawn.h, ...) come first
  add_dependencies(turtlesim_client_test ${catkin_EXPORTED_TARGETS})
endif()
