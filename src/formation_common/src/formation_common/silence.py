"""When a pose stream counts as silent: one rule for every node that stops on one (the formation
node, the coordinator, each formation agent, the emergency stop). ROS-free.

A pose older than the timeout in ROS time is not enough: under simulated time at
``real_time_factor:=0`` nothing but the turtles already driven paces the simulator while the
team starts up, and it runs at a hundred times real time and more; a robot_pose delivered
25 ms late is then 2 s old in ROS time although its stream never stopped (the "turtle1 stall" of
the 50- and 100-turtle runs: turtle1, the one turtle that exists from the start, was reported
silent again and again while the others were spawned). So a stream is silent when its latest
pose is older than the timeout in ROS time and nothing has come for as long in wall time too. On
wall time (a lab's robots, ``sim:=none``) the two are one and the rule is the plain timeout.
"""


def silent(age, wall_age, timeout):
    """Whether a pose stream is silent: its latest pose ``age`` s old in ROS time, ``wall_age``
    s of wall time since it arrived, against ``timeout`` s."""
    return age > timeout and wall_age > timeout
