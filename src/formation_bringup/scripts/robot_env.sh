#!/bin/bash
# env-loader of machines.launch: roslaunch runs every robot's nodes as `robot_env.sh [options]
# roslaunch -c ...` over ssh (launch_machines writes the options from the hosts file). It sets up
# the robot's ROS environment (the workspace's devel or install space, this robot's own address),
# checks that the others can reach the robot at that address, and runs the command.
#   --robot NAME   the robot's agent name, for the messages
#   --ws PATH      the catkin workspace on the robot (else ROBOT_WS, else the one this script is in)
#   --ros-ip IP    the robot's address as the others reach it (else ROS_IP, else the first
#                  address of `hostname -I`); the master's address comes from roslaunch
# A wrong address (not this host's, loopback, or one the master cannot be reached from) stops
# here with a message naming the robot and the address: roslaunch shows it and fails.
set -e
robot="$(hostname)"
while [ $# -gt 0 ]; do
  case "$1" in
    --robot) robot="$2"; shift 2 ;;
    --ws) ROBOT_WS="$2"; shift 2 ;;
    --ros-ip) ROS_IP="$2"; export ROS_IP; unset ROS_HOSTNAME; shift 2 ;;
    *) break ;;
  esac
done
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
  echo "robot_env.sh: robot $robot (host $(hostname)): no devel/setup.bash or install/setup.bash in ${ws} (set the host's workspace in the hosts file)" >&2
  exit 1
fi
# Debian's python3 first: a pyenv python3 has no rospy.
export PATH="/usr/bin:/bin:$PATH" PYENV_VERSION=system
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  ROS_IP="$(hostname -I | awk '{print $1}')"
  export ROS_IP
fi
/usr/bin/python3 -m formation_bringup.address_check "$robot"
exec "$@"
