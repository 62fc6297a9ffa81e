cmake_minimum_required(VERSION 3.0.2)
project(formation_common)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()

# The unit tests (test/unit, pytest) run from the workspace's `make unit`; there is no node.
