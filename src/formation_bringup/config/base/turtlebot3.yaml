# base:=turtlebot3 (Burger: the OpenCR firmware clamps at about 0.21 m/s and 2.63 rad/s,
# headless_turtlesim.bases.PROFILES): the controller asks for no more than the base gives,
# 0.2 m/s (a little under the clamp); 1.5 rad/s is inside its 2.63.
max_linear: 0.2    # m/s
max_angular: 1.5   # rad/s
