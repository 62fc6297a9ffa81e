#!/bin/bash
# Installs the Debian packages the workspace needs (build, run, test). Idempotent: when every
# package is already installed it only asks dpkg, which takes well under a second.
set -euo pipefail
PKGS=(
  ros-core-dev ros-message-generation rosbash
  python3-rospy python3-rosbag python3-rostest python3-roslaunch python3-rosunit python3-rosnode
  python3-rostopic python3-rosservice python3-rosparam python3-rosmsg
  python3-std-msgs python3-geometry-msgs python3-std-srvs python3-rosgraph-msgs
  python3-tf2-ros python3-tf2-msgs
  python3-numpy python3-yaml python3-pil
  python3-pytest python3-hypothesis python3-pyflakes catkin-lint
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  if [ "$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
