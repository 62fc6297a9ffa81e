#!/bin/bash
# env-loader of machines.launch: roslaunch runs every remote node as `robot_env.sh <command>`
# over ssh. It sets up the robot's ROS environment (the workspace's devel or install space, this
# robot's own address) and runs the command.
#   ROBOT_WS     the catkin workspace on the robot (default: the one this script is in)
#   ROS_IP       the robot's address as the others reach it (default: the first address of
#                `hostname -I`); the master's address comes from roslaunch (ROS_MASTER_URI)
set -e
here="$(cd "$(dirname "$0")" && pwd)"
ws="${ROBOT_WS:-}"
if [ -z "$ws" ]; then
  ws="$here"
  while [ "$ws" != / ] && [ ! -f "$ws/devel/setup.bash" ] && [ ! -f "$ws/install/setup.bash" ]; do
    ws="$(dirname "$ws")"
  done
fi
if [ -f "$ws/devel/setup.bash" ]; then
  source "$ws/devel/setup.bash"
elif [ -f "$ws/install/setup.bash" ]; then
  source "$ws/install/setup.bash"
else
  echo "robot_env.sh: no devel/setup.bash or install/setup.bash in ${ws} (set ROBOT_WS)" >&2
  exit 1
fi
# Debian's python3 first: a pyenv python3 has no rospy.
export PATH="/usr/bin:/bin:$PATH" PYENV_VERSION=system
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  ROS_IP="$(hostname -I | awk '{print $1}')"
  export ROS_IP
fi
exec "$@"
