# Every robot's planar pose in one message: where the per-robot safety filters read their
# neighbours (one subscription per robot, not one per pair of robots). Published by the headless
# simulator (~team_poses_rate), by formation_safety's team_poses from each robot's robot_pose,
# or by a lab's own localization that sees them all (a motion-capture bridge).
Header header                  # stamp: when published; frame_id: the frame of the poses (world)
string[] names                 # the robots
geometry_msgs/Pose2D[] poses   # x, y (m) and theta (rad) of each, in header.frame_id
time[] stamps                  # when each pose was measured: its age makes a neighbour stale
