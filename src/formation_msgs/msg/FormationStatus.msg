# The formation node's state (~status, latched): published when it changes (formation or
# rotation asked for, first update with every pose, formation reached, agents going silent or
# coming back) and otherwise about once a second of ROS time.
Header header           # stamp: ROS time of this status; frame_id: the frame of the goals
string formation        # name of the active formation ('custom' after set_formation with positions)
float64 theta           # rotation of the formation, rad, counter-clockwise
float64[] positions     # the active formation Z*, row-major n x 2, in the order of agents
string[] agents         # the agents, in the order of the matrices' rows
float64[] workspace     # the arena [xmin, ymin, xmax, ymax], m (the config's); empty: none
float64 shape_error     # m (see ~shape_error); NaN until every agent's pose is in
time started            # ROS time of the first update of this formation with every pose (0: not yet)
bool reached            # the shape error has stayed under reached_tolerance for 1 s
time reached_at         # ROS time the shape error went under the tolerance for good (0: not yet)
float64 reached_in      # reached_at - started, s (NaN until reached)
uint32 change           # counts formation and rotation changes: a client waits for its own
string[] waiting        # agents whose robot_pose has not come yet
string[] silent         # agents without a robot_pose for more than stale_timeout: goals stopped
