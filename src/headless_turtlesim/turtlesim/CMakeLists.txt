cmake_minimum_required(VERSION 3.0.2)
project(turtlesim)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

add_message_files(FILES Color.msg Pose.msg)
add_service_files(FILES Kill.srv SetPen.srv Spawn.srv TeleportAbsolute.srv TeleportRelative.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)
