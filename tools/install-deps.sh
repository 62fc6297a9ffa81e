#!/bin/bash
# Installs the Debian packages the workspace needs: the build (catkin needs a C and a C++
# compiler even for Python-only packages), the nodes, the tools and the tests. Idempotent: when
# every package is already installed it only asks dpkg, which takes well under a second.
#   tools/install-deps.sh          install what is missing (as root, or through sudo)
#   tools/install-deps.sh --list   print the package list, one a line, and install nothing
# tools/test/unit/test_dependencies.py checks that every third-party Python module the
# workspace imports comes from one of these packages (or from a package they depend on).
set -euo pipefail
PKGS=(
  # build
  g++ cmake python3-setuptools python3-catkin-pkg ros-core-dev ros-message-generation catkin-lint
  # ROS, as the nodes, launch files and tests use it
  rosbash python3-rospy python3-rosbag python3-rostest python3-roslaunch python3-rosunit
  python3-rosnode python3-rostopic python3-rosservice python3-rosparam python3-rosmsg
  python3-rosgraph python3-rospkg python3-roslib python3-genpy
  python3-std-msgs python3-geometry-msgs python3-std-srvs python3-rosgraph-msgs
  python3-tf2-ros python3-tf2-msgs python3-visualization-msgs
  # rviz:=true, and make picture (rviz under Xvfb, a screenshot through python3-pil's XCB grab)
  rviz xvfb
  # localization:= and base_cmd_vel:= (a lab's motion capture and bases): topic_tools relay
  topic-tools
  # third-party Python
  python3-numpy python3-yaml python3-pil python3-matplotlib python3-scipy python3-cvxopt
  # tests
  python3-pytest python3-hypothesis python3-pyflakes
  # the C++ (roscpp) client's rostest: catkin's add_rostest_gtest
  libgtest-dev
  # machines.launch (roslaunch's ssh is paramiko, only recommended by python3-roslaunch) and
  # make test-hosts (network namespaces, a bad link without offloads, an sshd per host)
  python3-paramiko openssh-client openssh-server iproute2 ethtool
)
if [ "${1:-}" = --list ]; then printf '%s\n' "${PKGS[@]}"; exit 0; fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  if [ "$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi
  # Wait for another apt (unattended-upgrades, a second shell) instead of failing at once.
  LOCK=(-o DPkg::Lock::Timeout=600)
  $SUDO apt-get "${LOCK[@]}" update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get "${LOCK[@]}" install -y -q --no-install-recommends "${missing[@]}"
fi
