# The computers of config/default.yaml's team (formation_bringup.hosts): machines.launch runs each
# agent's nodes (pose_conv, first_turn_then_move, its safety filter, its formation_agent) on its
# host over ssh. Per host: address (required), user, workspace (the robot's path of this
# workspace; default: the lab's), ros_ip (the address its nodes advertise; default: its first),
# ssh_port, timeout (s to wait for the robot's roslaunch). The top-level user and workspace are
# every host's default.
user: turtlebot
hosts:
  turtle0: {address: turtlebot0}
  turtle1: {address: turtlebot1}
  turtle2: {address: turtlebot2}
  turtle3: {address: turtlebot3}
