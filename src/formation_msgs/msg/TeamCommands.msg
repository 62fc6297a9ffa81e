# The velocity commands one control tick gave several robots' bases, in one message: robot_nodes
# (one_process:=true) sends the headless simulator this in place of one cmd_vel delivery per
# robot (~team_cmd_vel of both). Each robot's <name>/cmd_vel is still published, to every other
# subscriber (a bag, a tool); only the simulator takes it from here.
Header header                   # stamp: the tick's ROS time (robot_nodes fed from /team_poses: the
                                # stamp of the team_poses its round answers; the headless simulator's
                                # ~pipelined has the commands act a fixed number of steps after it)
string[] names                  # the robots (the simulator's turtle names)
geometry_msgs/Twist[] commands  # each robot's command, as on its cmd_vel
