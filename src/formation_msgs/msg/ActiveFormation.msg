# The formation every formation_agent follows in distributed mode (the formation_coordinator's
# latched ~active_formation): published at start-up and on every set_formation / set_rotation.
Header header           # stamp: ROS time the formation was asked for; frame_id: frame of positions
string formation        # name of the formation ('custom' after set_formation with positions)
float64 theta           # rotation of the formation, rad, counter-clockwise
string[] agents         # the agents, in the order of positions' rows
float64[] positions     # Z*, row-major n x 2: each agent takes its own row and its neighbours'
uint32 change           # counts formation and rotation changes (0 at start-up)
